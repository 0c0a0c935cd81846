#include "freeswing/pipeline/treatment_report.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "freeswing/collision/collision_json.hpp"
#include "freeswing/core/json_writer.hpp"
#include "freeswing/dwwikp/map_json.hpp"
#include "freeswing/lock_angle/lock_angle_json.hpp"
#include "freeswing/planning/plan_json.hpp"
#include "freeswing/trajectory/trajectory_json.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/pipeline/summary_reader.hpp"

namespace freeswing {

namespace {

void write_vec3(JsonWriter& j, const Eigen::Vector3d& p) { j.array(std::vector<double>{p.x(), p.y(), p.z()}); }

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

std::vector<std::string> joint_columns(int n, const char* suffix) {
  std::vector<std::string> c;
  for (int i = 0; i < n; ++i) c.push_back("J" + std::to_string(i + 1) + suffix);
  return c;
}

void append(std::vector<std::string>& a, const std::vector<std::string>& b) { a.insert(a.end(), b.begin(), b.end()); }

// The values as the CSV files hold them (10 significant digits): the arrays Python draws from
// and the files `freeswing report` reads back give the same figures.
void as_written(std::vector<SeriesTable>& tables) {
  for (auto& t : tables)
    for (double& v : t.values) v = std::strtod(fmt(v).c_str(), nullptr);
}

void write_limits(JsonWriter& j, const MotionLimits& L) {
  std::vector<double> v(L.n()), a(L.n()), t(L.n());
  for (int i = 0; i < L.n(); ++i) {
    v[i] = L.velocity(i) * kDegPerRad, a[i] = L.acceleration(i) * kDegPerRad;
    t[i] = L.has_torque(i) ? L.torque(i) : NAN;
  }
  j.begin_object().key("max_velocity_deg_s").array(v).key("max_acceleration_deg_s2").array(a);
  j.key("max_torque_nm").array(t).key("velocity_source").array(L.velocity_source);
  j.key("acceleration_source").array(L.acceleration_source).end_object();
}

void write_bands(JsonWriter& j, const std::vector<ActiveJointBand>& bands) {
  j.begin_array();
  for (const auto& b : bands) {
    j.begin_object().field("active_joint", band_label(b));
    j.key("intervals_deg").begin_array();
    for (auto [lo, hi] : b.intervals) j.array(std::vector<double>{lo * kDegPerRad, hi * kDegPerRad});
    j.end_array().field("note", b.note).end_object();
  }
  j.end_array();
}

void write_adjustment(JsonWriter& j, const AdjustmentResult& a, double max_ee_excursion) {
  const PassiveResult& P = a.passive;
  const PassiveOptions& o = a.passive_options;
  const int n = static_cast<int>(a.q_failure.size());
  j.begin_object();
  j.field("failed_joint", "J" + std::to_string(a.failed + 1));
  j.field("controller", P.controller).field("active_joint", a.active_joint).field("axis_relation", a.axis_relation);
  // Which active joint and controller decided, what else was tried, and the per-joint bands.
  j.field("active_spec", a.active_spec).field("decision", a.decision);
  std::vector<std::string> act{a.active_joint};
  if (P.active_joints.size() > 1) {
    act.clear();
    for (int i : P.active_joints) act.push_back("J" + std::to_string(i + 1));
  }
  j.key("active_joints").array(act);
  if (!P.solver_status.empty()) {  // ocp: what IPOPT did
    j.key("ocp").begin_object().field("solver_status", P.solver_status).field("iterations", P.solver_iterations);
    j.field("duration_s", P.reference_duration).field("solve_cpu_s", P.solve_seconds);
    j.field("warm_started", P.warm_started).end_object();
  }
  j.key("attempts").begin_array();
  for (const auto& t : a.attempts) {
    j.begin_object().field("controller", t.controller).field("active_joint", "J" + std::to_string(t.active + 1));
    if (!t.joints.empty()) {
      std::vector<std::string> js;
      for (int i : t.joints) js.push_back("J" + std::to_string(i + 1));
      j.key("active_joints").array(js);
    }
    j.field("reached", t.reached).field("passive_settle_time_s", t.passive_settle_time);
    j.field("closest_deg", t.closest * kDegPerRad).field("message", t.message).end_object();
  }
  j.end_array();
  j.key("reachable_bands");
  write_bands(j, a.bands);
  j.field("omega_n", o.gains.omega_n).field("zeta", o.gains.zeta).field("kp", o.gains.kp()).field("kd", o.gains.kd());
  j.field("friction", P.friction).field("dt_s", o.dt);
  j.key("q_failure_deg").array(rad_to_deg(a.q_failure)).key("dq_failure_deg_s").array(rad_to_deg(a.dq_failure));
  j.field("settled", P.settled).field("target_deg", a.target * kDegPerRad);
  j.field("passive_final_deg", P.passive_final * kDegPerRad).field("passive_error_deg", P.passive_error * kDegPerRad);
  j.field("passive_settle_time_s", P.passive_settle_time);
  j.field("active_initial_deg", a.q_failure(a.active) * kDegPerRad).field("active_final_deg", P.active_final * kDegPerRad);
  j.field("active_setpoint_deg", P.qa_star * kDegPerRad);
  j.field("brake", o.brake).field("brake_in_motion", P.brake_in_motion);
  j.field("active_cruise_speed_deg_s", P.cruise_speed * kDegPerRad);
  j.field("active_speed_at_brake_deg_s", P.active_speed_at_brake * kDegPerRad);
  j.field("active_settle_time_s", P.active_settle_time).field("peak_active_torque_nm", P.peak_torque);
  j.key("post_brake_configuration_deg");
  if (a.q_post_brake.size()) j.array(rad_to_deg(a.q_post_brake)); else j.null();
  j.key("passive_stage").begin_object();
  j.field("duration_s", P.t_end).field("reference_duration_s", P.reference_duration);
  j.key("active_limits").begin_object().field("max_velocity_deg_s", P.limits.velocity * kDegPerRad)
      .field("max_acceleration_deg_s2", P.limits.acceleration * kDegPerRad)
      .field("max_torque_nm", P.limits.torque > 0 ? P.limits.torque : NAN)
      .field("velocity_source", P.limits.velocity_source).field("acceleration_source", P.limits.acceleration_source)
      .end_object();
  j.field("peak_velocity_ratio", P.limits.velocity > 0 ? P.peak_active_speed / P.limits.velocity : NAN);
  j.field("peak_acceleration_ratio", P.limits.acceleration > 0 ? P.peak_active_acceleration / P.limits.acceleration : NAN);
  j.field("peak_torque_nm", P.peak_torque);
  j.field("peak_torque_ratio", P.limits.torque > 0 ? P.peak_torque / P.limits.torque : NAN);
  j.field("slowdowns", P.slowdowns).field("min_coupling", P.min_coupling);
  j.field("passive_peak_speed_deg_s", P.peak_passive_speed * kDegPerRad);
  const double pv = a.limits.n() ? a.limits.velocity(a.failed) : NAN;
  j.field("passive_peak_speed_ratio", P.peak_passive_speed / pv);
  j.key("limit_stop").begin_object().field("hits", P.stop_hits).field("first_time_s", P.first_stop_time)
      .field("angle_deg", P.stop_angle * kDegPerRad).end_object();
  j.field("max_ee_excursion_m", a.passive_max_ee_excursion);
  j.end_object();
  j.field("passive_max_ee_excursion_m", a.passive_max_ee_excursion);
  j.field("final_configuration_source", a.final_q_source);
  j.key("target_configuration_deg");
  if (a.final_q.size()) j.array(rad_to_deg(a.final_q)); else j.null();
  if (a.healthy_done) {
    const HealthyResult& H = a.healthy;
    j.field("stage2_settled", H.settled).field("stage2_settle_time_s", H.settle_time);
    j.field("stage2_final_error_deg", H.final_error * kDegPerRad);
    j.key("healthy_stage").begin_object();
    j.field("duration_s", H.duration).field("settle_time_s", H.settle_time);
    j.field("series_duration_s", !H.t.empty() ? H.t.back() : std::isnan(H.series_end_as_read) ? 0.0 : H.series_end_as_read);  // adjust_healthy.csv's last t
    j.key("motion_deg").array(rad_to_deg(H.motion));
    j.field("motion_norm_deg", H.motion.norm() * kDegPerRad);
    j.field("peak_velocity_ratio", H.peak_velocity_ratio).field("peak_acceleration_ratio", H.peak_acceleration_ratio);
    j.field("peak_torque_ratio", H.peak_torque_ratio);
    std::vector<double> pt(n, NAN);
    for (size_t i = 0; i < H.free_joints.size(); ++i) pt[H.free_joints[i]] = H.peak_torque[i];
    j.key("peak_torque_nm").array(pt);
    j.field("slowdowns", H.slowdowns).field("max_ee_excursion_m", H.max_ee_excursion);
    j.end_object();
    j.field("healthy_max_ee_excursion_m", H.max_ee_excursion);
  } else {
    j.field("stage2_settled", false).field("stage2_settle_time_s", NAN).field("stage2_final_error_deg", NAN);
    j.key("healthy_stage").null();
    j.field("healthy_max_ee_excursion_m", NAN);
  }
  j.field("max_ee_excursion_bound_m", max_ee_excursion);
  // The failed joint's brake: the torque it holds once engaged (docs/dynamics.md, "The brake's holding torque").
  j.key("brake_hold").begin_object();
  j.field("brake_torque_nm", a.brake_torque > 0 ? a.brake_torque : NAN).field("brake_torque_source", a.brake_torque_source);
  j.field("peak_holding_torque_nm", a.peak_holding_torque).field("peak_stage", a.peak_holding_stage);
  j.field("peak_time_s", a.peak_holding_time).field("ratio", a.holding_torque_ratio);
  j.field("passive_stage_nm", a.passive_holding_torque);
  j.field("healthy_stage_nm", a.healthy.t.empty() && std::isnan(a.healthy.series_end_as_read) ? NAN : a.healthy.peak_holding_torque);
  j.end_object();
  j.field("ee_position_error_m", a.ee_position_error).field("ee_attitude_error_rad", a.ee_attitude_error);
  j.key("final_configuration_deg");
  if (a.q_final.size()) j.array(rad_to_deg(a.q_final)); else j.null();
  j.field("status", a.status).field("message", a.message);
  j.end_object();
}

}  // namespace

void write_json(JsonWriter& j, const AdjustmentResult& a) { write_adjustment(j, a, a.max_ee_excursion); }

std::string adjustment_json(const AdjustmentResult& a) {
  JsonWriter j;
  write_json(j, a);
  return j.str();
}

std::vector<SeriesTable> adjustment_series(const AdjustmentResult& a) {
  std::vector<SeriesTable> out;
  const int n = static_cast<int>(a.q_failure.size());
  if (!a.passive.series.t.empty()) {
    const Series& S = a.passive.series;
    SeriesTable T{"adjust_passive.csv",
                  {"t_s", "active_deg", "passive_deg", "active_rate_deg_s", "passive_rate_deg_s", "active_torque_nm",
                   "ee_excursion_m"},
                  {}};
    // Every joint: angle, rate and torque (the locked ones still, at their brakes' torque).
    for (int k = 1; k <= n; ++k)
      for (const char* c : {"_deg", "_rate_deg_s", "_torque_nm"}) T.columns.push_back("J" + std::to_string(k) + c);
    const bool all = a.passive_joint_torque.size() == S.t.size() * static_cast<size_t>(n);
    for (size_t i = 0; i < S.t.size(); ++i) {
      T.values.insert(T.values.end(), {S.t[i], S.qa[i] * kDegPerRad, S.qp[i] * kDegPerRad, S.dqa[i] * kDegPerRad,
                                       S.dqp[i] * kDegPerRad, S.tau[i], a.passive_excursion[i]});
      const bool whole = S.n_all == n && S.Q.size() == S.t.size() * static_cast<size_t>(n);  // ocp: every joint
      for (int k = 0; k < n; ++k) {
        const double q = whole ? S.Q[i * n + k] : k == a.active ? S.qa[i] : k == a.failed ? S.qp[i] : a.q_failure(k);
        const double v = whole ? S.dQ[i * n + k] : k == a.active ? S.dqa[i] : k == a.failed ? S.dqp[i] : 0.0;
        T.values.insert(T.values.end(), {q * kDegPerRad, v * kDegPerRad, all ? a.passive_joint_torque[i * n + k] : NAN});
      }
    }
    out.push_back(std::move(T));
  }
  if (a.healthy_done && !a.healthy.t.empty()) {
    const HealthyResult& H = a.healthy;
    SeriesTable T{"adjust_healthy.csv", {"t_s"}, {}};
    append(T.columns, joint_columns(n, "_deg"));
    T.columns.push_back("ee_excursion_m");
    for (size_t m = 0; m < H.t.size(); ++m) {
      T.values.push_back(H.t[m]);
      for (int i = 0; i < n; ++i) T.values.push_back(H.Q[m * n + i] * kDegPerRad);
      T.values.push_back(H.excursion[m]);
    }
    out.push_back(std::move(T));
  }
  as_written(out);
  return out;
}

std::vector<CsvFile> adjustment_series_csv(const AdjustmentResult& a) {
  std::vector<CsvFile> out;
  for (const auto& t : adjustment_series(a)) out.push_back({t.name, to_csv(t)});
  return out;
}

std::string treatment_summary_json(const Scenario& s, const TreatmentResult& r,
                                   const std::vector<std::pair<std::string, double>>& after_total) {
  JsonWriter j;
  j.begin_object();
  j.field("summary_version", kSummaryVersion);  // summary_reader.hpp reads this version
  j.field("scenario", s.name).field("robot", r.robot_name).field("reach_m", r.reach);
  j.field("failed_joint", "J" + std::to_string(r.failed + 1));
  j.field("status", r.status == 0 ? "done" : "infeasible").field("exit_code", r.status);
  j.field("stage", to_string(r.stage));  // the stage that decided it (done: the last one run)
  j.field("message", r.message);
  j.key("q_at_failure_deg").array(rad_to_deg(s.q_at_failure));
  j.key("pose_at_failure").begin_object();
  j.key("position_m");
  write_vec3(j, r.pose_at_failure.p);
  j.key("rotation").begin_array();
  for (int i = 0; i < 3; ++i) j.array(std::vector<double>{r.pose_at_failure.R(i, 0), r.pose_at_failure.R(i, 1), r.pose_at_failure.R(i, 2)});
  j.end_array().end_object();
  j.key("gravity_m_s2");
  if (s.gravity) write_vec3(j, *s.gravity); else j.null();
  if (r.limits.n()) {
    j.key("limits");
    write_limits(j, r.limits);
  }

  {
    const auto& C = r.collision;
    j.key("collision").begin_object().field("active", C.active).field("clearance_m", C.clearance);
    j.key("obstacles").begin_array();
    for (const auto& o : C.obstacles) {
      j.begin_object().field("name", o.name);
      write_json_fields(j, o.shape);
      j.end_object();
    }
    j.end_array();
    j.key("self_pairs").begin_array();
    for (const auto& [a, b] : C.self_pairs) j.array(std::vector<std::string>{a, b});
    j.end_array();
    j.field("at_failure_collides", C.at_failure).field("at_failure_pair", C.at_failure_pair);
    if (C.at_failure) j.field("at_failure_penetration_m", C.at_failure_depth);
    j.field("allowed_matrix", C.matrix_source);
    j.key("allowed_pairs").begin_array();
    for (const auto& p : C.allowed_pairs)
      j.begin_object().field("link1", p.link1).field("link2", p.link2).field("reason", p.reason).end_object();
    j.end_array();
    j.key("passive_stage");
    write_json(j, C.passive, C.passive_pair);
    j.key("healthy_stage");
    write_json(j, C.healthy, C.healthy_pair);
    j.key("warnings").array(C.warnings);
    j.end_object();
  }

  const LockAngleResult& L = r.lock;
  j.key("lock_angle").begin_object();
  write_json_fields(j, L);
  // What the treatment did with the study's answer.
  j.field("unrestricted_best_angle_deg", grid_deg(L, r.unrestricted_best_angle));
  j.field("note", r.lock_note);
  j.key("reachable_range_deg");
  if (std::isfinite(r.reach_lo)) j.array(std::vector<double>{r.reach_lo * kDegPerRad, r.reach_hi * kDegPerRad}); else j.null();
  // The healthy joints' bands the study was given (also when it or the adjustment found nothing).
  j.key("reachable_bands");
  write_bands(j, r.adjustment.bands);
  j.end_object();

  if (L.ok && !r.adjustment.passive.controller.empty()) {
    j.key("adjustment");
    write_adjustment(j, r.adjustment, r.max_ee_excursion);
  }
  if (r.map.grid.size() > 0) {
    j.key("map").begin_object();
    write_json_fields(j, r.map);
    j.field("locked_angle_deg", grid_deg(r.lock, r.lock_angle));
    j.end_object();
  }
  j.key("tasks").begin_array();
  for (const auto& T : r.tasks) {
    j.begin_object().field("name", T.name).field("ok", T.ok).field("message", T.message);
    j.key("start");
    write_vec3(j, T.start);
    j.key("goal");
    write_vec3(j, T.goal);
    j.field("r", s.planning.r).field("u_min", s.planning.u_min).field("reduced", s.planning.reduce);
    j.field("corner_cutting", s.planning.corner_cutting);
    j.key("path");
    write_json(j, T.main);
    j.key("path_unreduced");
    write_json(j, T.main_raw);
    j.key("replanned_around").begin_array();
    for (const auto& c : T.replanned_around) j.value(c);
    j.end_array();
    j.key("compare").begin_array();
    for (const auto& c : T.compare) write_json(j, c);
    j.end_array();
    j.key("trajectory").begin_object();
    write_json_fields(j, T.trajectory);
    j.key("collision");
    write_json(j, T.collision, T.collision_pair);
    j.end_object();
    j.end_object();
  }
  j.end_array();
  j.key("stage_times_s").begin_object();
  double total = 0;
  for (const auto& [name, t] : r.stage_times) j.field(name, t), total += t;
  j.field("total", total);
  for (const auto& [name, t] : after_total) j.field(name, t);
  j.end_object();
  j.end_object();
  return j.str();
}

std::vector<SeriesTable> treatment_series(const Robot& robot, const TreatmentResult& r) {
  std::vector<SeriesTable> out;
  const int n = robot.n();
  {
    // One row per angle of set C; the choice's columns (NaN where the angle does not compete):
    // its Pareto member nearest in motion, and how many of its configurations are on the front.
    SeriesTable T{"lock_angle.csv", {"angle_deg", "volume_m3", "volume_std_m3", "tied", "reachable", "pareto",
                                     "ikpi", "motion_deg", "time_s", "chosen"}, {}};
    const LockAngleResult& L = r.lock;
    for (size_t ci = 0; ci < L.candidates.size(); ++ci) {
      const auto& c = L.candidates[ci];
      int front = 0, near = -1;
      for (int m : c.configurations)
        if (L.set_a[m].pareto && (++front, near < 0 || L.set_a[m].motion < L.set_a[near].motion)) near = m;
      const LockConfiguration* P = near >= 0 ? &L.set_a[near] : nullptr;
      T.values.insert(T.values.end(), {c.angle_deg, c.volume, c.volume_std, c.tied ? 1.0 : 0.0,
                                       c.reachable ? 1.0 : 0.0, double(front), P ? P->ikpi : NAN,
                                       P ? P->motion * kDegPerRad : NAN, P ? P->time : NAN,
                                       L.ok && int(ci) == L.best ? 1.0 : 0.0});
    }
    out.push_back(std::move(T));
  }
  for (auto& f : adjustment_series(r.adjustment)) out.push_back(std::move(f));
  for (const auto& task : r.tasks) {
    const Trajectory& X = task.trajectory;
    if (X.t.empty() || X.qd.size() != X.t.size() || X.qdd.size() != X.t.size()) continue;
    SeriesTable T{"trajectory_" + task.name + ".csv", {"t_s", "segment"}, {}};
    append(T.columns, joint_columns(n, "_deg"));
    append(T.columns, joint_columns(n, "_rate_deg_s"));
    append(T.columns, joint_columns(n, "_acc_deg_s2"));
    append(T.columns, joint_columns(n, "_torque_nm"));
    append(T.columns, {"x_m", "y_m", "z_m"});
    for (size_t m = 0; m < X.t.size(); ++m) {
      T.values.push_back(X.t[m]);
      T.values.push_back(X.segment[m]);
      for (int i = 0; i < n; ++i) T.values.push_back(X.q[m](i) * kDegPerRad);
      for (int i = 0; i < n; ++i) T.values.push_back(X.qd[m](i) * kDegPerRad);
      for (int i = 0; i < n; ++i) T.values.push_back(X.qdd[m](i) * kDegPerRad);
      for (int i = 0; i < n; ++i) T.values.push_back(m < X.tau.size() ? X.tau[m](i) : NAN);
      const Eigen::Vector3d p = position(robot, X.q[m].data());
      T.values.insert(T.values.end(), {p.x(), p.y(), p.z()});
    }
    out.push_back(std::move(T));
  }
  as_written(out);
  return out;
}

std::string to_csv(const SeriesTable& t) {
  std::ostringstream o;
  for (size_t c = 0; c < t.columns.size(); ++c) o << (c ? "," : "") << t.columns[c];
  o << '\n';
  const size_t w = t.columns.size();
  for (size_t k = 0; k < t.values.size(); ++k) o << fmt(t.values[k]) << ((k + 1) % w ? ',' : '\n');
  return o.str();
}

std::vector<CsvFile> treatment_series_csv(const Robot& robot, const TreatmentResult& r) {
  std::vector<CsvFile> out;
  for (const auto& t : treatment_series(robot, r)) out.push_back({t.name, to_csv(t)});
  return out;
}

}  // namespace freeswing
