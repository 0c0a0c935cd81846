// OMPL planners on the DWWIKP map, in R³ (docs/method.md §7, past the paper): a state is valid iff its cell
// has U >= u_min, a motion is valid iff every cell its segment crosses is (exact voxel traversal,
// no sampling resolution), and the objective is ∫ (1 + r/U) ds, integrated exactly over the
// traversed cells. Any ompl::base::PlannerAllocator can be wrapped (see planner_registry.cpp).
#ifdef FREESWING_HAVE_OMPL
#include "planning/planner_ompl.hpp"

#include <ompl/base/Goal.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "freeswing/core/error.hpp"
#include "freeswing/planning/voxel_traversal.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace freeswing {

namespace {

Eigen::Vector3d vec(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1], v->values[2]};
}

class VoxelMotionValidator : public ob::MotionValidator {
 public:
  VoxelMotionValidator(const ob::SpaceInformationPtr& si, const PlanMap& m, float lo, Traversal mode)
      : ob::MotionValidator(si), m_(m), lo_(lo), mode_(mode) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    return segment_passable(m_.grid, m_.u, lo_, vec(s1), vec(s2), mode_);
  }
  // Also reports the last valid state: just before the first impassable cell the segment enters.
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    double t_bad = 0;
    const bool ok = traverse_segment(m_.grid, vec(s1), vec(s2), mode_,
                                     [&](const Index3&, std::int64_t f, double t0, double) {
                                       t_bad = t0;
                                       return m_.u[f] >= lo_;
                                     });
    if (!ok) {
      const double t = std::max(0.0, t_bad - 1e-9);
      if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, t, last_valid.first);
      last_valid.second = t;
    }
    return ok;
  }

 private:
  PlanMap m_;
  float lo_;
  Traversal mode_;
};

class IkpiObjective : public ob::OptimizationObjective {
 public:
  IkpiObjective(const ob::SpaceInformationPtr& si, const PlanMap& m, double r, float lo, double u_max,
                Traversal mode)
      : ob::OptimizationObjective(si), m_(m), r_(r), lo_(lo), rate_min_(1.0 + r / u_max), mode_(mode) {
    description_ = "integral of (1 + r/U) ds over the voxel traversal";
    setCostThreshold(ob::Cost(0.0));  // never satisfied: optimize for the whole time limit
    setCostToGoHeuristic([this](const ob::State* s, const ob::Goal* goal) {
      const auto* region = goal->as<ob::GoalRegion>();
      return ob::Cost(std::max(0.0, region->distanceGoal(s)) * rate_min_);
    });
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State* s1, const ob::State* s2) const override {
    const Eigen::Vector3d a = vec(s1), b = vec(s2);
    const double len = (b - a).norm();
    // The same integral as measure_path: cells sharing one interval cost the worst of them.
    double c = 0, g0 = 0, g1 = 0, grate = 0;
    const bool ok = traverse_segment(m_.grid, a, b, mode_, [&](const Index3&, std::int64_t f, double t0, double t1) {
      const float u = m_.u[f];
      if (!(u >= lo_)) return false;
      if (t1 > t0) {
        const double rate = 1.0 + r_ / u;
        if (t0 == g0 && t1 == g1) {
          grate = std::max(grate, rate);
        } else {
          c += (g1 - g0) * len * grate;
          g0 = t0, g1 = t1, grate = rate;
        }
      }
      return true;
    });
    c += (g1 - g0) * len * grate;
    return ok ? ob::Cost(c) : infiniteCost();
  }
  ob::Cost motionCostHeuristic(const ob::State* s1, const ob::State* s2) const override {
    return ob::Cost((vec(s2) - vec(s1)).norm() * rate_min_);  // admissible: U <= U_max
  }

 private:
  PlanMap m_;
  double r_;
  float lo_;
  double rate_min_;
  Traversal mode_;
};

class OmplPlanner : public Planner {
 public:
  explicit OmplPlanner(ob::PlannerAllocator alloc) : alloc_(std::move(alloc)) {}
  PlannerOutput solve(const PlanMap& m, const PlanRequest& q, float lo) override {
    const auto turn = seeded_ompl_run(q.seed);
    const GridSpec& g = m.grid;
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    const Eigen::Vector3d hi = g.max_corner();
    for (int a = 0; a < 3; ++a) {
      bounds.setLow(a, g.origin(a));
      bounds.setHigh(a, hi(a));
    }
    space->setBounds(bounds);
    og::SimpleSetup ss(space);
    const ob::SpaceInformationPtr si = ss.getSpaceInformation();
    ss.setStateValidityChecker([&m, lo](const ob::State* s) {
      Index3 i;
      return m.grid.locate(vec(s), i) && m.u[m.grid.flat(i)] >= lo;
    });
    const Traversal mode = traversal_for(q.corner_cutting);
    si->setMotionValidator(std::make_shared<VoxelMotionValidator>(si, m, lo, mode));
    float u_max = 0.f;
    for (std::int64_t f = 0, n = g.size(); f < n; ++f)
      if (m.u[f] >= lo) u_max = std::max(u_max, m.u[f]);
    auto obj = std::make_shared<IkpiObjective>(si, m, q.r, lo, std::max(u_max, lo), mode);
    ss.setOptimizationObjective(obj);
    ob::ScopedState<> start(space), goal(space);
    for (int a = 0; a < 3; ++a) {
      start[a] = q.start(a);
      goal[a] = q.goal(a);
    }
    ss.setStartAndGoalStates(start, goal);
    ob::PlannerPtr planner = alloc_(si);
    apply_ompl_params(*planner, q.params);
    ss.setPlanner(planner);
    ss.setup();
    const ob::PlannerStatus status = ss.solve(ob::timedPlannerTerminationCondition(q.time_limit));

    PlannerOutput out;
    ob::PlannerData pd(si);
    planner->getPlannerData(pd);
    out.expansions = pd.numVertices();
    out.found = ss.haveExactSolutionPath();
    out.status = out.found ? "exact solution" : "no path within the time limit (" + status.asString() + ")";
    if (out.found) {
      const og::PathGeometric& path = ss.getSolutionPath();
      for (std::size_t k = 0; k < path.getStateCount(); ++k) out.waypoints.push_back(vec(path.getState(k)));
      out.search_cost = path.cost(obj).value();
    }
    return out;
  }

 private:
  ob::PlannerAllocator alloc_;
};

}  // namespace

std::unique_lock<std::mutex> seeded_ompl_run(std::uint64_t seed) {
  static std::mutex turns;
  std::unique_lock<std::mutex> turn(turns);
  // RNG::setSeed restarts the seed sequence even after generators exist; it then logs an error
  // that is only true of a process whose runs interleave (they cannot here: one run at a time).
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto s = static_cast<std::uint_fast32_t>((seed + 1) & 0xffffffffu);
  ompl::RNG::setSeed(s == 0 ? 1 : s);  // 0 is not a seed for OMPL
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  return turn;
}

std::unique_ptr<Planner> make_ompl_planner(ob::PlannerAllocator alloc) {
  return std::make_unique<OmplPlanner>(std::move(alloc));
}

void apply_ompl_params(ob::Planner& planner, const std::map<std::string, std::string>& params) {
  auto& ps = planner.params();
  for (const auto& [name, value] : params) {
    bool set = false;
    try {
      set = ps.setParam(name, value);
    } catch (const std::exception&) {  // OMPL's lexical cast of the text
    }
    require(set, "params['" + name + "']: " + planner.getName() + " refuses the value '" + value + "'" +
                     (ps.hasParam(name) && !ps[name].getRangeSuggestion().empty()
                          ? " (range " + ps[name].getRangeSuggestion() + ")"
                          : std::string()));
  }
}

std::vector<PlannerParam> ompl_planner_params(const ob::PlannerAllocator& alloc) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);  // some getters warn about deprecated options
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  space->setBounds(0.0, 1.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([](const ob::State*) { return true; });
  const ob::PlannerPtr planner = alloc(si);
  std::map<std::string, std::string> values;
  planner->params().getParams(values);
  std::vector<PlannerParam> out;
  for (const auto& [name, value] : values)
    out.push_back({name, value, planner->params()[name].getRangeSuggestion()});
  return out;
}

}  // namespace freeswing
#endif  // FREESWING_HAVE_OMPL
