// `ompl-joint:*`: OMPL planners in the locked arm's joint space, a comparison for the Cartesian
// planners on the map. The state is the n − 1 free joints within their limits; a state is valid
// when the arm does not collide; a motion (straight in joint space) is valid when the certified
// check finds no contact along it (collision_world.hpp). The goal: every collision-free IK
// solution of the locked arm at the goal position with the given attitude. Objective: joint-space
// path length. The end-effector does not hold the attitude between start and goal.
#ifdef FREESWING_HAVE_OMPL
#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>

#include "planning/planner_ompl.hpp"
#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/ik/ik.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace freeswing {

namespace {

struct Arm {
  const JointSpaceContext* ctx;
  std::vector<int> free;  // the healthy joints, 0-based
  Eigen::VectorXd full(const ob::State* s) const {
    Eigen::VectorXd q = ctx->q_start;
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    for (size_t k = 0; k < free.size(); ++k) q(free[k]) = v->values[k];
    return q;
  }
  void set(ob::State* s, const Eigen::VectorXd& q) const {
    auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    for (size_t k = 0; k < free.size(); ++k) v->values[k] = q(free[k]);
  }
};

using Clock = std::chrono::steady_clock;

// The deadline bookkeeping shared by the validity checker and the motion validator: past the
// deadline every state and motion is refused (conservative: the planner stops on its own
// condition, the simplifier keeps the path it has) and no collision check begins.
struct Deadline {
  Clock::time_point at = Clock::time_point::max();
  Clock::time_point last_check{};  // when the last collision check began
  // Start a check now, or false past the deadline.
  bool begin() {
    const Clock::time_point now = Clock::now();
    if (now >= at) return false;
    last_check = std::max(last_check, now);
    return true;
  }
};

class CertifiedMotion : public ob::MotionValidator {
 public:
  CertifiedMotion(const ob::SpaceInformationPtr& si, const Arm& arm, std::shared_ptr<Deadline> deadline)
      : ob::MotionValidator(si),
        arm_(arm),
        query_(arm.ctx->collision ? std::make_shared<CollisionQuery>(*arm.ctx->collision) : nullptr),
        deadline_(std::move(deadline)) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    if (!si_->isValid(b)) return false;
    if (!arm_.ctx->collision) return true;
    const Eigen::VectorXd qa = arm_.full(a), qb = arm_.full(b);
    // Most motions a planner proposes collide: a coarse boolean scan of the segment (far cheaper
    // than the distances the certificate needs) rejects them before the certificate is tried.
    const int k = std::max(2, static_cast<int>(std::ceil((qb - qa).cwiseAbs().maxCoeff() / kScanStep)));
    for (int i = 1; i < k; ++i) {
      if (!deadline_->begin()) return false;
      const Eigen::VectorXd q = qa + (double(i) / k) * (qb - qa);
      if (query_->collides(q.data())) return false;
    }
    const MotionCheck m = check_motion(*query_, *arm_.ctx->collision, {0.0, 1.0}, {qa, qb}, true, deadline_->at);
    deadline_->last_check = std::max(deadline_->last_check, m.last_evaluation);
    if (m.ok) certified_.push_back({qa, qb});
    return m.ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last) const override {
    // Bisection for the last valid point (only some planners ask).
    if (checkMotion(a, b)) return true;
    double lo = 0, hi = 1;
    ob::State* m = si_->allocState();
    for (int it = 0; it < 20; ++it) {
      const double t = 0.5 * (lo + hi);
      si_->getStateSpace()->interpolate(a, b, t, m);
      (checkMotion(a, m) ? lo : hi) = t;
    }
    if (last.first) si_->getStateSpace()->interpolate(a, b, lo, last.first);
    last.second = lo;
    si_->freeState(m);
    return false;
  }
  // Is the straight motion u → v part of a motion this validator certified? Up to 1e-12 rad
  // per joint off its line (the rounding of OMPL's interpolation, which the shortcutting cuts
  // certified motions at): at most 1e-12 rad × the arm's reach off the certified sweep, far
  // below the 1e-9 m to which the certificate's distances are computed.
  bool certified(const Eigen::VectorXd& u, const Eigen::VectorXd& v) const {
    if (!arm_.ctx->collision) return true;
    constexpr double kTol = 1e-12;
    auto on = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& d, double dd, const Eigen::VectorXd& x) {
      const double t = dd > 0 ? std::clamp((x - a).dot(d) / dd, 0.0, 1.0) : 0.0;
      return (a + t * d - x).cwiseAbs().maxCoeff() <= kTol;
    };
    for (const auto& [a, b] : certified_) {
      const Eigen::VectorXd d = b - a;
      const double dd = d.squaredNorm();
      if (on(a, d, dd, u) && on(a, d, dd, v)) return true;
    }
    return false;
  }

 private:
  static constexpr double kScanStep = 2.0 * M_PI / 180;  // rad, any joint, between scanned states
  Arm arm_;
  std::shared_ptr<CollisionQuery> query_;  // the planner runs on one thread
  std::shared_ptr<Deadline> deadline_;
  mutable std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> certified_;  // the motions found free
};

class OmplJointPlanner : public Planner {
 public:
  explicit OmplJointPlanner(ob::PlannerAllocator alloc) : alloc_(std::move(alloc)) {}
  PlannerOutput solve(const PlanMap&, const PlanRequest& q, float) override {
    // The whole call (goal IK, search, shortcutting, certification) within the time limit: the
    // search until 70 % of it, the shortcutting until 90 %, in the rest the certification of any
    // segment of the result that is not part of a motion already certified. No collision check
    // begins after the limit; one in progress at a deadline ends after the configuration it is
    // on (one configuration's distances: the margin by which the call may overrun).
    const Clock::time_point t0 = Clock::now();
    const auto at = [&](double f) {
      return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f * q.time_limit));
    };
    const auto turn = seeded_ompl_run(q.seed);
    const JointSpaceContext& c = *q.joint;
    const Robot& robot = *c.robot;
    const int n = robot.n();
    Arm arm{&c, {}};
    for (int i = 0; i < n; ++i)
      if (i != c.locked) arm.free.push_back(i);
    const int m = static_cast<int>(arm.free.size());
    auto space = std::make_shared<ob::RealVectorStateSpace>(m);
    ob::RealVectorBounds bounds(m);
    for (int k = 0; k < m; ++k) {
      bounds.setLow(k, robot.joints()[arm.free[k]].lower);
      bounds.setHigh(k, robot.joints()[arm.free[k]].upper);
    }
    space->setBounds(bounds);
    og::SimpleSetup ss(space);
    const ob::SpaceInformationPtr si = ss.getSpaceInformation();
    auto query = c.collision ? std::make_shared<CollisionQuery>(*c.collision) : nullptr;
    auto deadline = std::make_shared<Deadline>();
    deadline->at = at(1.0);
    ss.setStateValidityChecker([arm, query, deadline](const ob::State* s) {
      if (!query) return true;
      if (!deadline->begin()) return false;
      const Eigen::VectorXd qf = arm.full(s);
      return !query->collides(qf.data());
    });
    auto motion = std::make_shared<CertifiedMotion>(si, arm, deadline);
    si->setMotionValidator(motion);
    ss.setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

    PlannerOutput out;
    auto finish = [&](PlannerOutput& o) -> PlannerOutput& {
      if (deadline->last_check != Clock::time_point{})
        o.last_check_s = std::chrono::duration<double>(deadline->last_check - t0).count();
      return o;
    };
    const std::string late = "no path within the time limit";
    ob::ScopedState<> start(space);
    arm.set(start.get(), c.q_start);
    if (query) {
      if (!deadline->begin()) return out.status = late + " (before the start was checked)", finish(out);
      if (query->collides(c.q_start.data())) return out.status = "no path: the start configuration collides", finish(out);
    }
    // Goal states: the collision-free IK solutions at the goal.
    Frame pose;
    pose.R = c.attitude;
    pose.p = q.goal;
    IkSolutions sols;
    ik_locked(robot, c.locked, c.q_start(c.locked), pose, sols);
    auto goals = std::make_shared<ob::GoalStates>(si);
    for (int k = 0; k < sols.size(); ++k) {
      const Eigen::VectorXd g = Eigen::Map<const Eigen::VectorXd>(sols[k], n);
      bool inside = true;
      for (int i = 0; i < n; ++i) inside = inside && g(i) >= robot.joints()[i].lower && g(i) <= robot.joints()[i].upper;
      if (!inside) continue;
      if (query) {
        if (!deadline->begin()) return out.status = late + " (while the goal solutions were checked)", finish(out);
        if (query->collides(g.data())) continue;
      }
      ob::ScopedState<> gs(space);
      arm.set(gs.get(), g);
      goals->addState(gs);
    }
    if (goals->getStateCount() == 0)
      return out.status = "no path: no collision-free IK solution of the locked arm at the goal", finish(out);
    ss.setStartState(start);
    ss.setGoal(goals);
    ob::PlannerPtr planner = alloc_(si);
    apply_ompl_params(*planner, q.params);
    ss.setPlanner(planner);
    ss.setup();
    const Clock::time_point search_end = at(0.7), simplify_end = at(0.9);
    deadline->at = search_end;
    const ob::PlannerStatus status = ss.solve(ob::PlannerTerminationCondition([&] { return Clock::now() >= search_end; }));
    ob::PlannerData pd(si);
    planner->getPlannerData(pd);
    out.expansions = pd.numVertices();
    out.found = ss.haveExactSolutionPath();
    out.status = out.found ? "exact solution" : late + " (" + status.asString() + ")";
    if (!out.found) return finish(out);
    // Shortcutting (OMPL's PathSimplifier, every change through the certified motion check), no
    // B-spline smoothing: the arm stops at each vertex of the joint path (rest-to-rest moves,
    // joint_path_trajectory), so fewer vertices make a faster motion, and a straight segment
    // keeps its certificate.
    og::PathGeometric& path = ss.getSolutionPath();
    const og::PathGeometric found = path;  // the search's own path (its edges were certified)
    deadline->at = simplify_end;
    og::PathSimplifier simplifier(si, ss.getGoal());
    const ob::PlannerTerminationCondition until_end([&] { return Clock::now() >= simplify_end; });
    for (int round = 0; round < 5 && !until_end; ++round) {
      bool changed = simplifier.reduceVertices(path);
      if (!until_end) simplifier.collapseCloseVertices(path);
      if (!until_end) changed = simplifier.shortcutPath(path) || changed;
      if (!until_end) changed = simplifier.findBetterGoal(path, until_end) || changed;
      if (!changed) break;
    }
    // Certified segment by segment: each is part of a motion the validator certified, or is
    // certified now, before the time limit. Failing that, the search's own path (the same test);
    // failing that, no path.
    deadline->at = at(1.0);
    std::string why;
    auto certify = [&](const og::PathGeometric& p) {
      std::vector<Eigen::VectorXd> J;
      for (std::size_t k = 0; k < p.getStateCount(); ++k) J.push_back(arm.full(p.getState(k)));
      for (std::size_t k = 1; k < J.size(); ++k) {
        if (motion->certified(J[k - 1], J[k])) continue;
        const MotionCheck cert = check_motion(*query, *c.collision, {0.0, 1.0}, {J[k - 1], J[k]}, true, deadline->at);
        deadline->last_check = std::max(deadline->last_check, cert.last_evaluation);
        if (!cert.ok) {
          why = cert.pair;
          return std::vector<Eigen::VectorXd>{};
        }
      }
      return J;
    };
    out.joint_path = certify(path);
    out.search_cost = path.length();
    if (out.joint_path.empty()) {
      out.joint_path = certify(found);
      out.search_cost = found.length();
    }
    if (out.joint_path.empty()) {
      out.found = false;
      out.status = "no path: the joint path was not certified (" + why + ")";
      return finish(out);
    }
    // The end-effector through the joint path, at joint steps of at most 1°.
    out.waypoints.push_back(q.start);
    for (std::size_t k = 1; k < out.joint_path.size(); ++k) {
      const Eigen::VectorXd &a = out.joint_path[k - 1], &b = out.joint_path[k];
      const int steps = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / kRadPerDeg)));
      for (int s = 1; s <= steps; ++s) {
        const Eigen::VectorXd qs = a + (double(s) / steps) * (b - a);
        out.waypoints.push_back(position(robot, qs.data()));
      }
    }
    out.waypoints.back() = q.goal;  // FK of the goal solution, up to the IK's accuracy
    return finish(out);
  }

 private:
  ob::PlannerAllocator alloc_;
};

}  // namespace

std::unique_ptr<Planner> make_ompl_joint_planner(ob::PlannerAllocator alloc) {
  return std::make_unique<OmplJointPlanner>(std::move(alloc));
}

}  // namespace freeswing
#endif  // FREESWING_HAVE_OMPL
