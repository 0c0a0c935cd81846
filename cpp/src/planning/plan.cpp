// plan(): input validation, the planner run, point reduction and the path measures shared by all
// planners, so that every planner's result is measured the same way.
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/robot.hpp"
#include "freeswing/planning/planner.hpp"

namespace freeswing {

namespace {

std::string fmt_point(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << "[" << p.x() << ", " << p.y() << ", " << p.z() << "] m";
  return s.str();
}

std::string fmt_cell(const Index3& i) {
  return "(" + std::to_string(i[0]) + ", " + std::to_string(i[1]) + ", " + std::to_string(i[2]) + ")";
}

// What keeps an endpoint from being used on this map (outside it, in an unreachable cell, below
// u_min; empty: nothing). Not finite is bad input: InputError.
std::string endpoint_infeasible(const PlanMap& m, const Eigen::Vector3d& p, const std::string& what, bool constrained,
                                double u_min) {
  require(p.allFinite(), what + ": must be 3 finite numbers (m)");
  Index3 i;
  if (!m.grid.locate(p, i))
    return what + ": " + fmt_point(p) + " is outside the map (box " + fmt_point(m.grid.origin) + " to " +
           fmt_point(m.grid.max_corner()) + ")";
  const float u = m.u[m.grid.flat(i)];
  if (std::isnan(u)) return what + ": " + fmt_point(p) + " lies in an unreachable cell " + fmt_cell(i) + " of the map";
  if (constrained && !(u >= passability_threshold(true, u_min))) {
    std::ostringstream s;
    s << what << ": " << fmt_point(p) << " lies in cell " << fmt_cell(i) << " whose IKPI " << u
      << " is below u_min = " << u_min;
    return s.str();
  }
  return {};
}

// A result without a path: no waypoints, its measures NaN (not 0: nothing was measured).
void no_path(PlanResult& res) {
  res.waypoints.clear();
  res.length_m = res.cost = res.search_cost = std::numeric_limits<double>::quiet_NaN();
  res.min_ikpi = res.mean_ikpi = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

float passability_threshold(bool constrained, double u_min) {
  if (!constrained) return -std::numeric_limits<float>::infinity();
  return std::max(static_cast<float>(u_min), std::numeric_limits<float>::denorm_min());
}

void validate_map(const PlanMap& m, const std::string& what) {
  m.grid.validate(what);
  require(m.u != nullptr, what + ": no values");
  for (std::int64_t f = 0, n = m.grid.size(); f < n; ++f) {
    const float u = m.u[f];
    if (!std::isnan(u) && !(u >= 0 && std::isfinite(u))) {
      std::ostringstream s;
      s << what << ": cell " << fmt_cell(m.grid.unflat(f)) << " holds " << u
        << "; expected NaN (unreachable) or a finite value >= 0";
      throw InputError(s.str());
    }
  }
}

PlanResult plan(const std::string& name, const PlanMap& m, const PlanRequest& q) {
  const PlannerInfo& info = find_planner(name);
  validate_map(m);
  require(std::isfinite(q.r) && q.r >= 0, "r: must be a finite number >= 0");
  require(std::isfinite(q.u_min) && q.u_min >= 0, "u_min: must be a finite number >= 0");
  require(std::isfinite(q.time_limit) && q.time_limit > 0, "time_limit: must be a positive number of seconds");
  require(q.memory_cap > 0, "memory_cap: must be positive (bytes)");
  for (const auto& [k, v] : q.params) {
    bool known = false;
    std::string names;
    for (const auto& par : info.spec.params) {
      known = known || par.name == k;
      names += (names.empty() ? "" : ", ") + par.name;
    }
    require(known, "params: " + name + " has no parameter '" + k + "'" +
                       (names.empty() ? std::string(" (it takes none)") : " (known: " + names + ")"));
  }
  auto planner = info.make();
  if (info.spec.joint_space)
    require(q.joint && q.joint->robot && q.joint->q_start.size() == q.joint->robot->n(),
            "planner: '" + name + "' plans in the locked arm's joint space and needs the arm (the "
            "robot, failed joint and start configuration; the treatment gives them)");
  const bool constrained = info.spec.honours_u_min;
  std::string infeasible = endpoint_infeasible(m, q.start, "start", constrained, q.u_min);
  if (infeasible.empty()) infeasible = endpoint_infeasible(m, q.goal, "goal", constrained, q.u_min);
  const float lo = passability_threshold(constrained, q.u_min);

  require(q.r <= caps::kPlanningR, "r: above the cap of 1e6 (the search costs r / U are floats)");
  if (!infeasible.empty()) {  // no search: the endpoints cannot be used on this map
    PlanResult res;
    res.request = q;
    res.planner = name;
    res.infeasible = infeasible;
    res.status = "infeasible endpoint";
    no_path(res);
    return res;
  }
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  PlannerOutput out;
  if (q.start == q.goal) {  // nothing to plan: the zero-length path, whatever the planner
    out.found = true;
    out.status = "start is the goal";
    out.waypoints = {q.start, q.goal};
  } else {
    out = planner->solve(m, q, lo);
  }
  PlanResult res;
  res.request = q;
  res.time_s = std::chrono::duration<double>(clock::now() - t0).count();
  res.planner = name;
  res.found = out.found;
  res.status = out.status;
  res.search_cost = out.search_cost;
  res.expansions = out.expansions;
  res.last_check_s = out.last_check_s;
  res.state_bytes_per_cell = out.state_bytes_per_cell;
  res.raw_waypoints = out.waypoints.size();
  res.waypoints = std::move(out.waypoints);
  res.joint_path = std::move(out.joint_path);
  if (!res.found) {
    no_path(res);
    return res;
  }
  if (q.reduce && !info.spec.joint_space) {
    t0 = clock::now();
    res.waypoints = reduce_path(m, res.waypoints, lo, traversal_for(q.corner_cutting));
    res.reduce_time_s = std::chrono::duration<double>(clock::now() - t0).count();
  }
  const PathMeasures pm = measure_path(m, res.waypoints, q.r, q.u_min, nullptr, traversal_for(q.corner_cutting));
  res.length_m = pm.length_m;
  res.cost = pm.cost;
  res.min_ikpi = pm.min_ikpi;
  res.mean_ikpi = pm.mean_ikpi;
  res.cells_passed = pm.cells_passed;
  res.cells_below_u_min = pm.cells_below_u_min;
  res.cells_unreachable = pm.cells_unreachable;
  return res;
}

}  // namespace freeswing
