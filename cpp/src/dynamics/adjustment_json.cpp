#include "freeswing/dynamics/adjustment_json.hpp"

#include "freeswing/core/units.hpp"

namespace freeswing {

namespace {

std::vector<double> deg(const Eigen::VectorXd& q) {
  std::vector<double> v(q.size());
  for (int i = 0; i < q.size(); ++i) v[i] = rad_to_deg(q(i));
  return v;
}

}  // namespace

void write_json(JsonWriter& j, const PassiveOptions& o) {
  j.begin_object();
  j.field("controller", o.controller).field("omega_n_rad_s", o.gains.omega_n).field("zeta", o.gains.zeta);
  j.key("friction_nms_per_rad");
  if (o.friction >= 0) j.value(o.friction); else j.null();
  j.field("friction_tau_s", o.friction_tau).field("dt_s", o.dt);
  j.field("tol_q_deg", rad_to_deg(o.tol_q)).field("tol_v_deg_s", rad_to_deg(o.tol_v));
  j.field("t_max_s", o.t_max).field("record_dt_s", o.record_dt).field("pfl_duration_s", o.pfl_duration);
  j.field("min_coupling", o.min_coupling).field("max_active_speed_deg_s", rad_to_deg(o.max_active_speed));
  j.field("enforce_active_limits", o.enforce_active_limits);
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
  j.end_object();
}

void write_json(JsonWriter& j, const HealthyOptions& o) {
  j.begin_object();
  j.field("omega_n_rad_s", o.gains.omega_n).field("zeta", o.gains.zeta).field("dt_s", o.dt);
  j.field("tol_q_deg", rad_to_deg(o.tol_q)).field("tol_v_deg_s", rad_to_deg(o.tol_v));
  j.field("t_max_s", o.t_max).field("record_dt_s", o.record_dt).field("gravity_m_s2", o.gravity);
  j.end_object();
}

void write_json(JsonWriter& j, const HealthyResult& r) {
  j.begin_object();
  j.field("settled", r.settled).field("settle_time_s", r.settle_time);
  j.field("final_error_deg", rad_to_deg(r.final_error));
  j.key("q_reached_deg").array(deg(r.q_reached));
  j.key("peak_torque_nm").array(r.peak_torque);
  std::vector<std::string> joints;
  for (int i : r.free_joints) joints.push_back("J" + std::to_string(i + 1));
  j.key("free_joints").array(joints);
  j.field("samples", static_cast<long long>(r.t.size()));
  j.end_object();
}

}  // namespace freeswing
