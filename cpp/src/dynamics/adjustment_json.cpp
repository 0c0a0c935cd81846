#include "freeswing/dynamics/adjustment_json.hpp"

#include <cmath>

#include "freeswing/core/units.hpp"

namespace freeswing {

void write_json(JsonWriter& j, const PassiveOptions& o) {
  j.begin_object();
  j.field("controller", o.controller).field("omega_n_rad_s", o.gains.omega_n).field("zeta", o.gains.zeta);
  j.key("friction_nms_per_rad");
  if (o.friction >= 0) j.value(o.friction); else j.null();
  j.field("friction_tau_s", o.friction_tau).field("dt_s", o.dt);
  j.field("tol_q_deg", rad_to_deg(o.tol_q)).field("tol_v_deg_s", rad_to_deg(o.tol_v));
  j.field("t_max_s", o.t_max).field("record_dt_s", o.record_dt).field("pfl_duration_s", o.pfl_duration);
  j.field("min_coupling", o.min_coupling);
  j.field("active_max_velocity_deg_s", rad_to_deg(o.active_max_velocity));
  j.field("active_max_acceleration_deg_s2", rad_to_deg(o.active_max_acceleration));
  j.field("active_max_torque_nm", o.active_max_torque).field("limit_margin", o.limit_margin);
  j.field("enforce_active_limits", o.enforce_active_limits).field("passive_stops", o.passive_stops);
  j.field("brake", o.brake);
  j.end_object();
}

void write_json(JsonWriter& j, const PassiveResult& r) {
  j.begin_object();
  j.field("controller", r.controller).field("friction_nms_per_rad", r.friction).field("settled", r.settled);
  j.field("passive_settle_time_s", r.passive_settle_time).field("active_settle_time_s", r.active_settle_time);
  j.field("passive_final_deg", rad_to_deg(r.passive_final)).field("active_final_deg", rad_to_deg(r.active_final));
  j.field("passive_error_deg", rad_to_deg(r.passive_error)).field("peak_torque_nm", r.peak_torque);
  j.field("qa_star_deg", rad_to_deg(r.qa_star)).field("min_coupling", r.min_coupling);
  j.field("t_end_s", r.t_end).field("shots", r.shots).field("samples", static_cast<long long>(r.series.t.size()));
  j.key("active_limits").begin_object().field("max_velocity_deg_s", rad_to_deg(r.limits.velocity));
  j.field("max_acceleration_deg_s2", rad_to_deg(r.limits.acceleration));
  j.field("max_torque_nm", r.limits.torque > 0 ? r.limits.torque : NAN);
  j.field("velocity_source", r.limits.velocity_source).field("acceleration_source", r.limits.acceleration_source);
  j.end_object();
  j.field("peak_active_speed_deg_s", rad_to_deg(r.peak_active_speed));
  j.field("peak_active_acceleration_deg_s2", rad_to_deg(r.peak_active_acceleration));
  j.field("reference_duration_s", r.reference_duration).field("slowdowns", r.slowdowns);
  j.field("peak_passive_speed_deg_s", rad_to_deg(r.peak_passive_speed));
  j.key("limit_stop").begin_object().field("hits", r.stop_hits).field("first_time_s", r.first_stop_time);
  j.field("angle_deg", rad_to_deg(r.stop_angle)).end_object();
  j.field("brake_in_motion", r.brake_in_motion).field("cruise_speed_deg_s", rad_to_deg(r.cruise_speed));
  j.field("active_speed_at_brake_deg_s", rad_to_deg(r.active_speed_at_brake));
  j.end_object();
}

void write_json(JsonWriter& j, const HealthyOptions& o) {
  j.begin_object();
  j.field("omega_n_rad_s", o.gains.omega_n).field("zeta", o.gains.zeta).field("dt_s", o.dt);
  j.field("tol_q_deg", rad_to_deg(o.tol_q)).field("tol_v_deg_s", rad_to_deg(o.tol_v));
  j.field("t_max_s", o.t_max).field("record_dt_s", o.record_dt).field("gravity_m_s2", o.gravity);
  j.field("limits_given", o.limits.n() > 0).field("limit_margin", o.limit_margin);
  j.end_object();
}

void write_json(JsonWriter& j, const HealthyResult& r) {
  j.begin_object();
  j.field("settled", r.settled).field("settle_time_s", r.settle_time);
  j.field("final_error_deg", rad_to_deg(r.final_error));
  j.key("q_reached_deg").array(rad_to_deg(r.q_reached));
  j.key("peak_torque_nm").array(r.peak_torque);
  std::vector<std::string> joints;
  for (int i : r.free_joints) joints.push_back("J" + std::to_string(i + 1));
  j.key("free_joints").array(joints);
  j.key("motion_deg").array(rad_to_deg(r.motion));
  j.field("duration_s", r.duration).field("slowdowns", r.slowdowns);
  j.field("peak_velocity_ratio", r.peak_velocity_ratio).field("peak_acceleration_ratio", r.peak_acceleration_ratio);
  j.field("peak_torque_ratio", r.peak_torque_ratio).field("max_ee_excursion_m", r.max_ee_excursion);
  j.field("samples", static_cast<long long>(r.t.size()));
  j.end_object();
}

}  // namespace freeswing
