#include "freeswing/trajectory/trajectory_json.hpp"

#include "freeswing/core/units.hpp"

namespace freeswing {

void write_json(JsonWriter& j, const TrajectoryOptions& o) {
  j.begin_object();
  j.field("ds_m", o.ds).field("max_joint_step_deg", rad_to_deg(o.max_joint_step)).field("dt_s", o.dt);
  j.field("gravity_m_s2", o.gravity).field("limits_given", o.limits.n() > 0);
  j.field("ik_tolerance", o.ik_tolerance).field("path_tolerance_m", o.path_tolerance);
  j.field("limit_tolerance", o.limit_tolerance);
  j.field("corners", o.corners == Corners::blend ? "blend" : "stop").field("blend_fraction", o.blend_fraction);
  j.end_object();
}

void write_json_fields(JsonWriter& j, const Trajectory& x) {
  j.field("ok", x.ok).field("message", x.message);
  j.field("duration_s", x.duration).field("samples", x.t.empty() && x.samples_as_read >= 0 ? x.samples_as_read : static_cast<long long>(x.t.size()));
  j.field("max_path_error_m", x.max_path_error).field("path_tolerance_m", x.options.path_tolerance);
  j.field("max_attitude_error_rad", x.max_attitude_error);
  j.field("max_velocity_ratio", x.max_velocity_ratio).field("max_acceleration_ratio", x.max_acceleration_ratio);
  j.field("max_torque_ratio", x.max_torque_ratio).field("slowdowns", x.slowdowns);
  j.field("dense_points", x.dense_points);
  // the flight time against the time-optimal law's and a bound no timing beats (docs/planning.md)
  j.field("flight_time_s", x.duration).field("time_law_s", x.time_law_duration);
  j.field("ratio_to_time_law", x.time_law_duration > 0 ? x.duration / x.time_law_duration : 1.0);
  j.field("rest_to_rest_lower_bound_s", x.lower_bound);
  j.field("corners", x.corners_blended ? "blend" : "stop");
  // what the arm follows: the planner's joint path, or the end-effector waypoints at the attitude
  j.field("follows", x.joint_path ? "joint_path" : "waypoints");
}

void write_json(JsonWriter& j, const Trajectory& x) {
  j.begin_object();
  write_json_fields(j, x);
  j.end_object();
}

}  // namespace freeswing
