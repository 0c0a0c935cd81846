#include "freeswing/pipeline/treatment_report.hpp"

#include <cstdio>
#include <sstream>

#include "freeswing/core/json_writer.hpp"

namespace freeswing {

namespace {

constexpr double kDeg = 180.0 / M_PI;

std::vector<double> deg(const Eigen::VectorXd& q) {
  std::vector<double> v(q.size());
  for (int i = 0; i < q.size(); ++i) v[i] = q(i) * kDeg;
  return v;
}

void write_vec3(JsonWriter& j, const Eigen::Vector3d& p) { j.array(std::vector<double>{p.x(), p.y(), p.z()}); }

void write_plan(JsonWriter& j, const PlanResult& p) {
  j.begin_object();
  j.field("planner", p.planner).field("found", p.found).field("status", p.status);
  j.key("waypoints").begin_array();
  for (const auto& w : p.waypoints) write_vec3(j, w);
  j.end_array();
  j.field("raw_waypoints", static_cast<long long>(p.raw_waypoints));
  j.field("length_m", p.length_m).field("cost", p.cost).field("min_ikpi", p.min_ikpi);
  j.field("mean_ikpi", p.mean_ikpi).field("cells_passed", static_cast<long long>(p.cells_passed));
  j.field("cells_below_u_min", static_cast<long long>(p.cells_below_u_min));
  j.field("cells_unreachable", static_cast<long long>(p.cells_unreachable));
  j.field("expansions", static_cast<long long>(p.expansions)).field("time_s", p.time_s);
  if (!p.joint_path.empty()) {
    j.key("joint_path_deg").begin_array();
    for (const auto& q : p.joint_path) j.array(deg(q));
    j.end_array();
  }
  j.end_object();
}

void write_shape(JsonWriter& j, const Shape& sh) {
  j.field("kind", sh.kind_name());
  const Eigen::Vector3d c = sh.pose.translation();
  j.key("center");
  write_vec3(j, c);
  j.key("rotation").begin_array();
  for (int i = 0; i < 3; ++i) j.array(std::vector<double>{sh.pose(i, 0), sh.pose(i, 1), sh.pose(i, 2)});
  j.end_array();
  if (sh.kind == Shape::Kind::Box) {
    j.key("size");
    write_vec3(j, sh.size);
  }
  if (sh.kind != Shape::Kind::Box && sh.kind != Shape::Kind::Mesh) j.field("radius", sh.radius);
  if (sh.kind == Shape::Kind::Cylinder || sh.kind == Shape::Kind::Capsule) j.field("length", sh.length);
  if (sh.kind == Shape::Kind::Mesh) j.field("file", sh.source).field("triangles", static_cast<long long>(sh.triangles.size()));
  Eigen::Vector3d lo, hi;
  sh.bounds(lo, hi);
  j.key("bounds").array(std::vector<double>{lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()});
}

void write_motion(JsonWriter& j, const MotionCheck& m, const std::string& pair) {
  j.begin_object().field("ok", m.ok).field("pair", pair);
  j.key("time_s");
  if (m.ok) j.null(); else j.value(m.time);
  // The closest approach at the checked configurations (the first contact when it collides).
  j.key("min_distance_m");
  if (std::isfinite(m.min_distance)) j.value(m.min_distance); else j.null();
  j.field("closest_pair", m.closest_pair);
  j.key("closest_time_s");
  if (std::isfinite(m.closest_time)) j.value(m.closest_time); else j.null();
  j.field("configurations_checked", static_cast<long long>(m.checked));
  j.end_object();
}

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

void write_limits(JsonWriter& j, const MotionLimits& L) {
  std::vector<double> v(L.n()), a(L.n()), t(L.n());
  for (int i = 0; i < L.n(); ++i) {
    v[i] = L.velocity(i) * kDeg, a[i] = L.acceleration(i) * kDeg;
    t[i] = L.has_torque(i) ? L.torque(i) : NAN;
  }
  j.begin_object().key("max_velocity_deg_s").array(v).key("max_acceleration_deg_s2").array(a);
  j.key("max_torque_nm").array(t).key("velocity_source").array(L.velocity_source);
  j.key("acceleration_source").array(L.acceleration_source).end_object();
}

void write_member(JsonWriter& j, const LockAngleResult& L, int s) {
  const LockConfiguration& m = L.set_a[s];
  double vol = NAN;
  for (const auto& c : L.candidates)
    if (c.angle == L.angles[m.angle_index]) vol = c.volume;
  j.begin_object().field("angle_deg", L.angles[m.angle_index] * kDeg);
  j.key("configuration_deg").array(deg(m.q));
  j.field("motion_deg", m.motion * kDeg).field("ikpi", m.ikpi).field("volume_m3", vol).end_object();
}

// Ends of each recorded configuration of the passive stage: the arm at failure with the
// active and passive joints where the series has them.
double passive_excursion(const Robot& robot, const AdjustmentResult& a, size_t i) {
  Eigen::VectorXd q = a.q_failure;
  q(a.active) = a.passive.series.qa[i];
  q(a.failed) = a.passive.series.qp[i];
  return (position(robot, q.data()) - a.pose_at_failure.p).norm();
}

void write_adjustment(JsonWriter& j, const Robot& robot, const AdjustmentResult& a, double max_ee_excursion) {
  const PassiveResult& P = a.passive;
  const PassiveOptions& o = a.passive_options;
  const int n = robot.n();
  j.begin_object();
  j.field("failed_joint", robot.joints()[a.failed].name);
  j.field("controller", P.controller).field("active_joint", a.active_joint).field("axis_relation", a.axis_relation);
  j.field("omega_n", o.gains.omega_n).field("zeta", o.gains.zeta).field("kp", o.gains.kp()).field("kd", o.gains.kd());
  j.field("friction", P.friction).field("dt_s", o.dt);
  j.key("q_failure_deg").array(deg(a.q_failure)).key("dq_failure_deg_s").array(deg(a.dq_failure));
  j.field("settled", P.settled).field("target_deg", a.target * kDeg);
  j.field("passive_final_deg", P.passive_final * kDeg).field("passive_error_deg", P.passive_error * kDeg);
  j.field("passive_settle_time_s", P.passive_settle_time);
  j.field("active_initial_deg", a.q_failure(a.active) * kDeg).field("active_final_deg", P.active_final * kDeg);
  j.field("active_setpoint_deg", P.qa_star * kDeg);
  j.field("active_settle_time_s", P.active_settle_time).field("peak_active_torque_nm", P.peak_torque);
  j.key("post_brake_configuration_deg");
  if (a.q_post_brake.size()) j.array(deg(a.q_post_brake)); else j.null();
  j.key("passive_stage").begin_object();
  j.field("duration_s", P.t_end).field("reference_duration_s", P.reference_duration);
  j.key("active_limits").begin_object().field("max_velocity_deg_s", P.limits.velocity * kDeg)
      .field("max_acceleration_deg_s2", P.limits.acceleration * kDeg)
      .field("max_torque_nm", P.limits.torque > 0 ? P.limits.torque : NAN)
      .field("velocity_source", P.limits.velocity_source).field("acceleration_source", P.limits.acceleration_source)
      .end_object();
  j.field("peak_velocity_ratio", P.limits.velocity > 0 ? P.peak_active_speed / P.limits.velocity : NAN);
  j.field("peak_acceleration_ratio", P.limits.acceleration > 0 ? P.peak_active_acceleration / P.limits.acceleration : NAN);
  j.field("peak_torque_nm", P.peak_torque);
  j.field("peak_torque_ratio", P.limits.torque > 0 ? P.peak_torque / P.limits.torque : NAN);
  j.field("slowdowns", P.slowdowns).field("min_coupling", P.min_coupling);
  j.field("passive_peak_speed_deg_s", P.peak_passive_speed * kDeg);
  const double pv = a.limits.n() ? a.limits.velocity(a.failed) : NAN;
  j.field("passive_peak_speed_ratio", P.peak_passive_speed / pv);
  j.key("limit_stop").begin_object().field("hits", P.stop_hits).field("first_time_s", P.first_stop_time)
      .field("angle_deg", P.stop_angle * kDeg).end_object();
  j.field("max_ee_excursion_m", a.passive_max_ee_excursion);
  j.end_object();
  j.field("passive_max_ee_excursion_m", a.passive_max_ee_excursion);
  j.field("final_configuration_source", a.final_q_source);
  j.key("target_configuration_deg");
  if (a.final_q.size()) j.array(deg(a.final_q)); else j.null();
  if (a.healthy_done) {
    const HealthyResult& H = a.healthy;
    j.field("stage2_settled", H.settled).field("stage2_settle_time_s", H.settle_time);
    j.field("stage2_final_error_deg", H.final_error * kDeg);
    j.key("healthy_stage").begin_object();
    j.field("duration_s", H.duration).field("settle_time_s", H.settle_time);
    j.key("motion_deg").array(deg(H.motion));
    j.field("motion_norm_deg", H.motion.norm() * kDeg);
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
  j.field("ee_position_error_m", a.ee_position_error).field("ee_attitude_error_rad", a.ee_attitude_error);
  j.key("final_configuration_deg");
  if (a.q_final.size()) j.array(deg(a.q_final)); else j.null();
  j.field("status", a.status).field("message", a.message);
  j.end_object();
}

}  // namespace

std::string adjustment_json(const Robot& robot, const AdjustmentResult& a, double max_ee_excursion) {
  JsonWriter j;
  write_adjustment(j, robot, a, max_ee_excursion);
  return j.str();
}

std::vector<CsvFile> adjustment_series_csv(const Robot& robot, const AdjustmentResult& a) {
  std::vector<CsvFile> out;
  const int n = robot.n();
  if (!a.passive.series.t.empty()) {
    const Series& S = a.passive.series;
    std::ostringstream o;
    o << "t_s,active_deg,passive_deg,active_rate_deg_s,passive_rate_deg_s,active_torque_nm,ee_excursion_m\n";
    for (size_t i = 0; i < S.t.size(); ++i)
      o << fmt(S.t[i]) << ',' << fmt(S.qa[i] * kDeg) << ',' << fmt(S.qp[i] * kDeg) << ',' << fmt(S.dqa[i] * kDeg)
        << ',' << fmt(S.dqp[i] * kDeg) << ',' << fmt(S.tau[i]) << ',' << fmt(passive_excursion(robot, a, i)) << '\n';
    out.push_back({"adjust_passive.csv", o.str()});
  }
  if (a.healthy_done && !a.healthy.t.empty()) {
    const HealthyResult& H = a.healthy;
    std::ostringstream o;
    o << "t_s";
    for (int i = 0; i < n; ++i) o << ",J" << i + 1 << "_deg";
    o << ",ee_excursion_m\n";
    for (size_t m = 0; m < H.t.size(); ++m) {
      o << fmt(H.t[m]);
      for (int i = 0; i < n; ++i) o << ',' << fmt(H.Q[m * n + i] * kDeg);
      o << ',' << fmt(H.excursion[m]) << '\n';
    }
    out.push_back({"adjust_healthy.csv", o.str()});
  }
  return out;
}

std::string treatment_summary_json(const Scenario& s, const TreatmentResult& r) {
  JsonWriter j;
  j.begin_object();
  j.field("scenario", s.name).field("robot", r.robot_name).field("reach_m", r.reach);
  j.field("failed_joint", "J" + std::to_string(r.failed + 1));
  j.field("status", r.status == 0 ? "done" : "infeasible").field("exit_code", r.status);
  j.field("message", r.message);
  j.key("q_at_failure_deg").array(deg(s.q_at_failure));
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
      write_shape(j, o.shape);
      j.end_object();
    }
    j.end_array();
    j.key("self_pairs").begin_array();
    for (const auto& [a, b] : C.self_pairs) j.array(std::vector<std::string>{a, b});
    j.end_array();
    j.field("at_failure_collides", C.at_failure).field("at_failure_pair", C.at_failure_pair);
    j.key("passive_stage");
    write_motion(j, C.passive, C.passive_pair);
    j.key("healthy_stage");
    write_motion(j, C.healthy, C.healthy_pair);
    j.key("warnings").array(C.warnings);
    j.end_object();
  }

  const LockAngleResult& L = r.lock;
  j.key("lock_angle").begin_object();
  j.field("ok", L.ok).field("message", L.message);
  j.field("set_a_count", L.set_a_count).field("set_b_count", L.set_b_count).field("set_c_count", L.set_c_count);
  j.field("set_a_colliding", L.set_a_colliding).field("set_b_colliding", L.set_b_colliding);
  j.key("thresholds").begin_object()
      .field("rule", L.threshold_rule == ThresholdRule::Absolute ? "absolute" : "top_fraction");
  if (L.threshold_rule == ThresholdRule::TopFraction) j.field("top_fraction", s.lock_angle.top_fraction);
  j.field("manipulability", L.w_min).field("condition_number", L.kappa_max)
      .field("min_singular_value", L.s_min).end_object();
  j.field("best_angle_deg", L.best_angle * kDeg);
  j.field("unrestricted_best_angle_deg", r.unrestricted_best_angle * kDeg);
  j.field("note", r.lock_note);
  j.key("reachable_range_deg");
  if (std::isfinite(r.reach_lo)) j.array(std::vector<double>{r.reach_lo * kDeg, r.reach_hi * kDeg}); else j.null();
  j.key("best_configuration_deg");
  if (L.ok) j.array(deg(L.best_q)); else j.null();
  if (L.ok) {
    const auto& bi = L.set_a[L.best_configuration].indices;
    j.key("best_indices").begin_object().field("manipulability", bi.manipulability)
        .field("condition_number", bi.condition_number).field("min_singular_value", bi.min_singular_value).end_object();
    j.field("best_ikpi", L.set_a[L.best_configuration].ikpi);
    // The choice among the tied angles and their set-B configurations: the winner and the one
    // the other rule would take, with the trade-off.
    j.key("choice").begin_object().field("rule", to_string(L.rule)).field("from_post_brake", L.from_braked);
    j.key("motion_from_deg").array(deg(L.motion_from));
    j.key("winner");
    write_member(j, L, L.best_configuration);
    j.key("other_rule");
    write_member(j, L, L.other_rule_configuration);
    j.end_object();
    j.key("tied_configurations").begin_array();
    for (const auto& c : L.candidates)
      if (c.tied)
        for (int m : c.configurations) write_member(j, L, m);
    j.end_array();
  }
  j.key("candidates").begin_array();
  for (const auto& c : L.candidates)
    j.begin_object().field("angle_deg", c.angle * kDeg).field("volume_m3", c.volume)
        .field("volume_std_m3", c.volume_std).field("tied", c.tied).end_object();
  j.end_array();
  j.key("grid").begin_object().key("origin");
  write_vec3(j, L.grid.origin);
  j.field("cell", L.grid.cell).key("shape").array(std::vector<long long>{L.grid.shape[0], L.grid.shape[1], L.grid.shape[2]});
  j.end_object();
  j.field("samples", static_cast<long long>(L.samples));
  j.end_object();

  if (L.ok && !r.adjustment.passive.controller.empty()) {
    j.key("adjustment");
    write_adjustment(j, Robot::from_file(s.robot_path), r.adjustment, r.max_ee_excursion);
  }
  if (r.map.grid.size() > 0) {
    j.key("map").begin_object();
    j.field("mode", map_mode_name(r.map.mode)).field("locked_angle_deg", r.lock_angle * kDeg);
    j.key("origin");
    write_vec3(j, r.map.grid.origin);
    j.field("cell", r.map.grid.cell);
    j.key("shape").array(std::vector<long long>{r.map.grid.shape[0], r.map.grid.shape[1], r.map.grid.shape[2]});
    j.field("cells", static_cast<long long>(r.map.grid.size()));
    j.field("reachable_cells", static_cast<long long>(r.map.reachable_cells()));
    if (!r.map.collision.empty()) {
      long long cells = 0;  // cells left empty only by collisions
      for (std::size_t c = 0; c < r.map.collision.size(); ++c)
        cells += r.map.collision[c] > 0 && std::isnan(r.map.ikpi[c]);
      j.field("collision_cells", cells);
    }
    j.field("samples", static_cast<long long>(r.map.samples)).field("coverage_ratio", r.map.coverage_ratio());
    const auto& N = r.map.normalization;
    j.key("normalization").begin_object()
        .key("manipulability").array(std::vector<double>{N.manipulability.lo, N.manipulability.hi})
        .key("condition_number").array(std::vector<double>{N.condition_number.lo, N.condition_number.hi})
        .key("min_singular_value").array(std::vector<double>{N.min_singular_value.lo, N.min_singular_value.hi})
        .field("kappa_scale", N.kappa_scale == KappaScale::Log ? "log" : "linear").end_object();
    if (r.map.mode == MapMode::FixedAttitudeBranch) {
      const BranchInfo& B = r.map.branch;
      const Index3 sc = r.map.grid.unflat(B.start_cell);
      j.key("branch").begin_object()
          .key("start_cell").array(std::vector<long long>{sc[0], sc[1], sc[2]})
          .field("start_distance_deg", B.start_distance * kDeg)
          .field("start_continued", B.start_continued)
          .field("max_step_deg", B.max_step * kDeg)
          .field("rejected_steps", static_cast<long long>(B.rejected_steps))
          .field("rejected_seams", static_cast<long long>(B.rejected_seams))
          .end_object();
    }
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
    write_plan(j, T.main);
    j.key("path_unreduced");
    write_plan(j, T.main_raw);
    j.key("compare").begin_array();
    for (const auto& c : T.compare) write_plan(j, c);
    j.end_array();
    const Trajectory& X = T.trajectory;
    j.key("trajectory").begin_object().field("ok", X.ok).field("message", X.message)
        .field("duration_s", X.duration).field("samples", static_cast<long long>(X.t.size()))
        .field("max_path_error_m", X.max_path_error).field("path_tolerance_m", s.trajectory.path_tolerance)
        .field("max_attitude_error_rad", X.max_attitude_error)
        .field("max_velocity_ratio", X.max_velocity_ratio)
        .field("max_acceleration_ratio", X.max_acceleration_ratio)
        .field("max_torque_ratio", X.max_torque_ratio).field("slowdowns", X.slowdowns);
    j.key("collision");
    write_motion(j, T.collision, T.collision_pair);
    j.end_object();
    j.end_object();
  }
  j.end_array();
  j.key("stage_times_s").begin_object();
  double total = 0;
  for (const auto& [name, t] : r.stage_times) j.field(name, t), total += t;
  j.field("total", total).end_object();
  j.end_object();
  return j.str();
}

std::vector<CsvFile> treatment_series_csv(const Robot& robot, const TreatmentResult& r) {
  std::vector<CsvFile> out;
  const int n = robot.n();
  {
    std::ostringstream o;
    o << "angle_deg,volume_m3,volume_std_m3,tied\n";
    for (const auto& c : r.lock.candidates)
      o << fmt(c.angle * kDeg) << ',' << fmt(c.volume) << ',' << fmt(c.volume_std) << ',' << (c.tied ? 1 : 0) << '\n';
    out.push_back({"lock_angle.csv", o.str()});
  }
  for (auto& f : adjustment_series_csv(robot, r.adjustment)) out.push_back(std::move(f));
  for (const auto& T : r.tasks) {
    const Trajectory& X = T.trajectory;
    if (X.t.empty() || X.qd.size() != X.t.size() || X.qdd.size() != X.t.size()) continue;
    std::ostringstream o;
    o << "t_s,segment";
    for (int i = 0; i < n; ++i) o << ",J" << i + 1 << "_deg";
    for (int i = 0; i < n; ++i) o << ",J" << i + 1 << "_rate_deg_s";
    for (int i = 0; i < n; ++i) o << ",J" << i + 1 << "_acc_deg_s2";
    for (int i = 0; i < n; ++i) o << ",J" << i + 1 << "_torque_nm";
    o << ",x_m,y_m,z_m\n";
    for (size_t m = 0; m < X.t.size(); ++m) {
      o << fmt(X.t[m]) << ',' << X.segment[m];
      for (int i = 0; i < n; ++i) o << ',' << fmt(X.q[m](i) * kDeg);
      for (int i = 0; i < n; ++i) o << ',' << fmt(X.qd[m](i) * kDeg);
      for (int i = 0; i < n; ++i) o << ',' << fmt(X.qdd[m](i) * kDeg);
      for (int i = 0; i < n; ++i) o << ',' << fmt(m < X.tau.size() ? X.tau[m](i) : NAN);
      const Eigen::Vector3d p = position(robot, X.q[m].data());
      o << ',' << fmt(p.x()) << ',' << fmt(p.y()) << ',' << fmt(p.z()) << '\n';
    }
    out.push_back({"trajectory_" + T.name + ".csv", o.str()});
  }
  return out;
}

}  // namespace freeswing
