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

namespace freeswing {

namespace {

std::vector<double> deg(const Eigen::VectorXd& q) {
  std::vector<double> v(q.size());
  for (int i = 0; i < q.size(); ++i) v[i] = q(i) * kDegPerRad;
  return v;
}

void write_vec3(JsonWriter& j, const Eigen::Vector3d& p) { j.array(std::vector<double>{p.x(), p.y(), p.z()}); }

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

}  // namespace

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
  j.field("unrestricted_best_angle_deg", r.unrestricted_best_angle * kDegPerRad);
  j.field("note", r.lock_note);
  j.key("reachable_range_deg");
  if (std::isfinite(r.reach_lo)) j.array(std::vector<double>{r.reach_lo * kDegPerRad, r.reach_hi * kDegPerRad}); else j.null();
  j.end_object();

  if (L.ok) {
    const PassiveResult& P = r.passive;
    j.key("adjustment").begin_object();
    j.field("controller", P.controller).field("active_joint", r.active_joint).field("axis_relation", r.axis_relation);
    j.field("omega_n", r.passive_options.gains.omega_n).field("zeta", r.passive_options.gains.zeta);
    j.field("friction", P.friction).field("dt_s", r.passive_options.dt);
    j.field("settled", P.settled).field("target_deg", L.best_angle * kDegPerRad);
    j.field("passive_final_deg", P.passive_final * kDegPerRad).field("passive_error_deg", P.passive_error * kDegPerRad);
    j.field("passive_settle_time_s", P.passive_settle_time).field("active_final_deg", P.active_final * kDegPerRad);
    j.field("active_settle_time_s", P.active_settle_time).field("peak_active_torque_nm", P.peak_torque);
    j.field("stage2_settled", r.healthy.settled).field("stage2_settle_time_s", r.healthy.settle_time);
    j.field("stage2_final_error_deg", r.stage2_final_error * kDegPerRad);
    j.field("ee_position_error_m", r.ee_position_error).field("ee_attitude_error_rad", r.ee_attitude_error);
    j.key("final_configuration_deg");
    if (r.q_final.size()) j.array(deg(r.q_final)); else j.null();
    j.end_object();
  }
  if (r.map.grid.size() > 0) {
    j.key("map").begin_object();
    write_json_fields(j, r.map);
    j.field("locked_angle_deg", r.lock_angle * kDegPerRad);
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
  j.field("total", total).end_object();
  j.end_object();
  return j.str();
}

std::vector<SeriesTable> treatment_series(const Robot& robot, const TreatmentResult& r) {
  std::vector<SeriesTable> out;
  const int n = robot.n();
  auto joints = [n](const char* suffix) {
    std::vector<std::string> c;
    for (int i = 0; i < n; ++i) c.push_back("J" + std::to_string(i + 1) + suffix);
    return c;
  };
  auto append = [](std::vector<std::string>& a, const std::vector<std::string>& b) { a.insert(a.end(), b.begin(), b.end()); };
  {
    SeriesTable T{"lock_angle.csv", {"angle_deg", "volume_m3", "volume_std_m3", "tied"}, {}};
    for (const auto& c : r.lock.candidates)
      T.values.insert(T.values.end(), {c.angle * kDegPerRad, c.volume, c.volume_std, c.tied ? 1.0 : 0.0});
    out.push_back(std::move(T));
  }
  if (!r.passive.series.t.empty()) {
    const Series& S = r.passive.series;
    SeriesTable T{"adjust_passive.csv",
                  {"t_s", "active_deg", "passive_deg", "active_rate_deg_s", "passive_rate_deg_s", "active_torque_nm"}, {}};
    for (size_t i = 0; i < S.t.size(); ++i)
      T.values.insert(T.values.end(), {S.t[i], S.qa[i] * kDegPerRad, S.qp[i] * kDegPerRad, S.dqa[i] * kDegPerRad,
                                       S.dqp[i] * kDegPerRad, S.tau[i]});
    out.push_back(std::move(T));
  }
  if (!r.healthy.t.empty()) {
    SeriesTable T{"adjust_healthy.csv", {"t_s"}, {}};
    append(T.columns, joints("_deg"));
    for (size_t m = 0; m < r.healthy.t.size(); ++m) {
      T.values.push_back(r.healthy.t[m]);
      for (int i = 0; i < n; ++i) T.values.push_back(r.healthy.Q[m * n + i] * kDegPerRad);
    }
    out.push_back(std::move(T));
  }
  for (const auto& task : r.tasks) {
    const Trajectory& X = task.trajectory;
    if (X.t.empty() || X.qd.size() != X.t.size() || X.qdd.size() != X.t.size()) continue;
    SeriesTable T{"trajectory_" + task.name + ".csv", {"t_s", "segment"}, {}};
    append(T.columns, joints("_deg"));
    append(T.columns, joints("_rate_deg_s"));
    append(T.columns, joints("_acc_deg_s2"));
    append(T.columns, {"x_m", "y_m", "z_m"});
    for (size_t m = 0; m < X.t.size(); ++m) {
      T.values.push_back(X.t[m]);
      T.values.push_back(X.segment[m]);
      for (int i = 0; i < n; ++i) T.values.push_back(X.q[m](i) * kDegPerRad);
      for (int i = 0; i < n; ++i) T.values.push_back(X.qd[m](i) * kDegPerRad);
      for (int i = 0; i < n; ++i) T.values.push_back(X.qdd[m](i) * kDegPerRad);
      const Eigen::Vector3d p = position(robot, X.q[m].data());
      T.values.insert(T.values.end(), {p.x(), p.y(), p.z()});
    }
    out.push_back(std::move(T));
  }
  // The values as the CSV files hold them (10 significant digits): the arrays Python draws from
  // and the files `freeswing report` reads back give the same figures.
  for (auto& t : out)
    for (double& v : t.values) v = std::strtod(fmt(v).c_str(), nullptr);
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
