#include "freeswing/planning/plan_json.hpp"

#include <vector>

#include "freeswing/core/units.hpp"

namespace freeswing {

void write_json(JsonWriter& j, const PlanRequest& q) {
  j.begin_object();
  j.field("start", q.start).field("goal", q.goal).field("r", q.r).field("u_min", q.u_min);
  j.field("reduce", q.reduce).field("corner_cutting", q.corner_cutting).field("seed", static_cast<long long>(q.seed));
  j.field("time_limit_s", q.time_limit).field("memory_cap_bytes", q.memory_cap);
  j.key("params").begin_object();
  for (const auto& [k, v] : q.params) j.field(k, v);
  j.end_object().end_object();
}

void write_json(JsonWriter& j, const PlanResult& p) {
  j.begin_object();
  j.field("planner", p.planner).field("found", p.found).field("status", p.status);
  j.key("waypoints").begin_array();
  for (const auto& w : p.waypoints) j.value(w);
  j.end_array();
  j.field("num_waypoints", static_cast<long long>(p.waypoints.size()));
  j.field("raw_waypoints", static_cast<long long>(p.raw_waypoints));
  j.field("length_m", p.length_m).field("cost", p.cost).field("search_cost", p.search_cost);
  j.field("min_ikpi", p.min_ikpi).field("mean_ikpi", p.mean_ikpi);
  j.field("cells_passed", static_cast<long long>(p.cells_passed));
  j.field("cells_below_u_min", static_cast<long long>(p.cells_below_u_min));
  j.field("cells_unreachable", static_cast<long long>(p.cells_unreachable));
  j.field("expansions", static_cast<long long>(p.expansions));
  j.field("state_bytes_per_cell", p.state_bytes_per_cell);
  j.field("time_s", p.time_s).field("reduce_time_s", p.reduce_time_s);
  if (!p.joint_path.empty()) {  // joint-space planners
    j.key("joint_path_deg").begin_array();
    for (const auto& q : p.joint_path) {
      std::vector<double> d(q.size());
      for (int i = 0; i < q.size(); ++i) d[i] = rad_to_deg(q(i));
      j.array(d);
    }
    j.end_array();
  }
  j.key("request");
  write_json(j, p.request);
  j.end_object();
}

void write_json(JsonWriter& j, const PlannerSpec& s) {
  j.begin_object();
  j.field("name", s.name).field("description", s.description);
  j.field("honours_u_min", s.honours_u_min).field("uses_time_limit", s.uses_time_limit);
  j.field("proves_infeasibility", s.proves_infeasibility).field("joint_space", s.joint_space);
  j.key("params").begin_array();
  for (const auto& p : s.params)
    j.begin_object().field("name", p.name).field("default", p.default_value).field("range", p.range).end_object();
  j.end_array().end_object();
}

}  // namespace freeswing
