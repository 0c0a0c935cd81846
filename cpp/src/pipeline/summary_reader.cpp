// summary.json → TreatmentResult, field by field in the serialiser's order (treatment_report.cpp
// and the stages' *_json.cpp). Each field is read by name, so a field added to the serialiser is
// one line added here. Values written in degrees or as ratios are inverted to the double the
// serialiser started from (`exact`), so that writing the read result again gives the same text.
#include "freeswing/pipeline/summary_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>

#include "core/input_file.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

namespace {

constexpr double kSummaryBytes = 512e6;  // summary.json text size (a map of many tasks' waypoints)

// A JSON value with its place in the file ("tasks[1].path.length_m"), for the messages.
class In {
 public:
  In(YAML::Node n, std::string field, const std::string* file) : n_(std::move(n)), field_(std::move(field)), file_(file) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(*file_ + ": field '" + field_ + "': " + why);
  }
  bool has(const std::string& k) const { return n_.IsMap() && n_[k]; }
  In operator[](const std::string& k) const {
    if (!n_.IsMap()) fail("expected an object");
    const YAML::Node v = n_[k];
    In out(v, field_.empty() ? k : field_ + "." + k, file_);
    if (!v) out.fail("missing");
    return out;
  }
  In operator[](std::size_t i) const { return In(n_[i], field_ + "[" + std::to_string(i) + "]", file_); }
  bool null() const { return n_.IsNull(); }
  std::size_t size() const {
    if (!n_.IsSequence()) fail("expected an array");
    return n_.size();
  }
  // null is a non-finite number (the writer writes NaN and ±inf as null)
  double num(double if_null = NAN) const {
    if (null()) return if_null;
    const std::string& s = scalar("a number");
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || n_.Tag() == "!") fail("expected a number, got '" + s + "'");
    return x;
  }
  long long integer() const {
    const std::string& s = scalar("an integer");
    char* end = nullptr;
    const long long x = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || n_.Tag() == "!") fail("expected an integer, got '" + s + "'");
    return x;
  }
  int int32() const { return static_cast<int>(integer()); }
  bool boolean() const {
    const std::string& s = scalar("true or false");
    if (n_.Tag() != "!" && s == "true") return true;
    if (n_.Tag() != "!" && s == "false") return false;
    fail("expected true or false, got '" + s + "'");
  }
  std::string str() const {
    const std::string& s = scalar("a string");
    if (n_.Tag() != "!") fail("expected a string, got '" + s + "'");
    return s;
  }
  std::vector<double> nums() const {
    std::vector<double> v(size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = (*this)[i].num();
    return v;
  }
  std::vector<std::string> strs() const {
    std::vector<std::string> v(size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = (*this)[i].str();
    return v;
  }
  Eigen::Vector3d vec3() const {
    if (size() != 3) fail("expected 3 numbers");
    return {(*this)[0].num(), (*this)[1].num(), (*this)[2].num()};
  }
  // "J3" → 2
  int joint() const {
    const std::string s = str();
    char* end = nullptr;
    const long j = s.size() > 1 && s[0] == 'J' ? std::strtol(s.c_str() + 1, &end, 10) : 0;
    if (j < 1 || (end && *end != '\0' && *end != '+')) fail("expected a joint 'J<k>', got '" + s + "'");
    return static_cast<int>(j - 1);
  }
  // the pairs of a JSON object, in the file's order
  std::vector<std::pair<std::string, In>> items() const {
    if (!n_.IsMap()) fail("expected an object");
    std::vector<std::pair<std::string, In>> v;
    for (const auto& kv : n_) {
      const std::string k = kv.first.Scalar();
      v.emplace_back(k, In(kv.second, field_ + "." + k, file_));
    }
    return v;
  }

 private:
  const std::string& scalar(const char* what) const {
    if (!n_.IsScalar()) fail(std::string("expected ") + what);
    return n_.Scalar();
  }
  YAML::Node n_;
  std::string field_;
  const std::string* file_;
};

// The double x near `guess` with f(x) == y (the value the serialiser computed y from): the
// nearest few doubles either way are tried, else the guess stays.
double exact(const std::function<double(double)>& f, double y, double guess) {
  if (!std::isfinite(y) || !std::isfinite(guess)) return guess;
  if (f(guess) == y) return guess;
  double lo = guess, hi = guess;
  for (int k = 0; k < 8; ++k) {
    lo = std::nextafter(lo, -INFINITY), hi = std::nextafter(hi, INFINITY);
    if (f(lo) == y) return lo;
    if (f(hi) == y) return hi;
  }
  return guess;
}
double rad(double deg) { return exact([](double r) { return r * kDegPerRad; }, deg, deg * kRadPerDeg); }
double rad(const In& v) { return rad(v.num()); }
// x from a written ratio x / limit
double times(double ratio, double limit) {
  return exact([limit](double x) { return x / limit; }, ratio, ratio * limit);
}
Eigen::VectorXd rad_vector(const In& v) {
  const std::vector<double> d = v.nums();
  Eigen::VectorXd q(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) q(i) = rad(d[i]);
  return q;
}
Eigen::VectorXd rad_vector_or_empty(const In& v) { return v.null() ? Eigen::VectorXd() : rad_vector(v); }

// ---- collision -------------------------------------------------------------------------------
Shape read_shape(const In& o) {
  Shape sh;
  const std::string kind = o["kind"].str();
  const char* kinds[] = {"box", "sphere", "cylinder", "capsule", "mesh"};
  const auto k = std::find_if(std::begin(kinds), std::end(kinds), [&](const char* n) { return kind == n; });
  if (k == std::end(kinds)) o["kind"].fail("unknown shape kind '" + kind + "'");
  sh.kind = static_cast<Shape::Kind>(k - std::begin(kinds));
  sh.pose.translation() = o["center"].vec3();
  const In R = o["rotation"];
  for (int i = 0; i < 3; ++i) sh.pose.linear().row(i) = R[i].vec3().transpose();
  if (sh.kind == Shape::Kind::Box) sh.size = o["size"].vec3();
  if (sh.kind != Shape::Kind::Box && sh.kind != Shape::Kind::Mesh) sh.radius = o["radius"].num();
  if (sh.kind == Shape::Kind::Cylinder || sh.kind == Shape::Kind::Capsule) sh.length = o["length"].num();
  if (sh.kind == Shape::Kind::Mesh) {  // its triangles are not in the file: its bounds and count are
    sh.source = o["file"].str();
    sh.triangles_as_read = o["triangles"].integer();
    const In b = o["bounds"];
    if (b.size() != 6) b.fail("expected 6 numbers (lo xyz, hi xyz)");
    for (int i = 0; i < 3; ++i) sh.bounds_lo_as_read(i) = b[i].num(), sh.bounds_hi_as_read(i) = b[i + 3].num();
  }
  return sh;
}

std::string read_check(const In& c, MotionCheck& m) {
  m.ok = c["ok"].boolean();
  m.time = c["time_s"].num();
  m.min_distance = c["min_distance_m"].num(INFINITY);
  m.closest_pair = c["closest_pair"].str();
  m.closest_time = c["closest_time_s"].num();
  m.checked = c["configurations_checked"].integer();
  return c["pair"].str();
}

void read_collision(const In& c, TreatmentResult::Collision& C) {
  C.active = c["active"].boolean();
  C.clearance = c["clearance_m"].num();
  const In obs = c["obstacles"];
  for (std::size_t i = 0; i < obs.size(); ++i) C.obstacles.push_back({obs[i]["name"].str(), read_shape(obs[i])});
  const In sp = c["self_pairs"];
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const auto p = sp[i].strs();
    if (p.size() != 2) sp[i].fail("expected two link names");
    C.self_pairs.emplace_back(p[0], p[1]);
  }
  C.at_failure = c["at_failure_collides"].boolean();
  C.at_failure_pair = c["at_failure_pair"].str();
  if (C.at_failure) C.at_failure_depth = c["at_failure_penetration_m"].num();
  C.matrix_source = c["allowed_matrix"].str();
  const In ap = c["allowed_pairs"];
  for (std::size_t i = 0; i < ap.size(); ++i)
    C.allowed_pairs.push_back({ap[i]["link1"].str(), ap[i]["link2"].str(), ap[i]["reason"].str()});
  C.passive_pair = read_check(c["passive_stage"], C.passive);
  C.healthy_pair = read_check(c["healthy_stage"], C.healthy);
  C.warnings = c["warnings"].strs();
}

// ---- lock angle ------------------------------------------------------------------------------
std::vector<ActiveJointBand> read_bands(const In& v) {
  std::vector<ActiveJointBand> out(v.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    ActiveJointBand& b = out[i];
    const In label = v[i]["active_joint"];
    const std::string s = label.str();
    b.joint = label.joint();
    if (s.find('+') != std::string::npos) {  // "J2+J3+J5"
      for (std::size_t p = 0; p < s.size();) {
        const std::size_t q = std::min(s.find('+', p), s.size());
        const std::string one = s.substr(p, q - p);
        char* end = nullptr;
        const long j = one.size() > 1 && one[0] == 'J' ? std::strtol(one.c_str() + 1, &end, 10) : 0;
        if (j < 1 || *end != '\0') label.fail("expected joints 'J<k>+J<l>...', got '" + s + "'");
        b.joints.push_back(static_cast<int>(j - 1));
        p = q + 1;
      }
    }
    const In iv = v[i]["intervals_deg"];
    for (std::size_t k = 0; k < iv.size(); ++k) {
      const auto lohi = iv[k].nums();
      if (lohi.size() != 2) iv[k].fail("expected [lo, hi]");
      b.intervals.emplace_back(rad(lohi[0]), rad(lohi[1]));
    }
    b.note = v[i]["note"].str();
  }
  return out;
}

void read_thresholds(const In& t, LockAngleResult& L) {
  const std::string rule = t["rule"].str();
  if (rule == "absolute") L.threshold_rule = ThresholdRule::Absolute;
  else if (rule == "top_fraction") L.threshold_rule = ThresholdRule::TopFraction;
  else if (rule == "relative") L.threshold_rule = ThresholdRule::Relative;
  else t["rule"].fail("expected absolute, top_fraction or relative, got '" + rule + "'");
  if (L.threshold_rule == ThresholdRule::TopFraction) L.top_fraction = t["top_fraction"].num();
  if (L.threshold_rule == ThresholdRule::Relative) {
    L.relative_margin = t["margin"].num();
    L.branch_margin = t["branch_margin"].num();
    L.branch_added = t["branch_added"].int32();
  }
  L.w_min = t["manipulability"].num();
  L.kappa_max = t["condition_number"].num();
  L.s_min = t["min_singular_value"].num();
}

void read_indices(const In& v, DegradedIndices& d) {
  d.manipulability = v["manipulability"].num();
  d.condition_number = v["condition_number"].num();
  d.min_singular_value = v["min_singular_value"].num();
}

// The index of a sweep angle given in degrees (added to the sweep when it is not there).
int angle_index(LockAngleResult& L, double deg) {
  for (std::size_t i = 0; i < L.angles_deg.size(); ++i)
    if (L.angles_deg[i] == deg) return static_cast<int>(i);
  L.angles_deg.push_back(deg);
  L.angles.push_back(deg * kRadPerDeg);
  return static_cast<int>(L.angles.size()) - 1;
}

// grid_deg's inverse: the swept angle, else the radians that print as `deg`.
double grid_angle(const LockAngleResult& L, const In& v) {
  const double deg = v.num();
  for (std::size_t i = 0; i < L.angles_deg.size(); ++i)
    if (L.angles_deg[i] == deg) return L.angles[i];
  return exact([&](double r) { return grid_deg(L, r); }, deg, deg * kRadPerDeg);
}

// A member of set A as write_member wrote it: the index of an equal member, or a new one.
int read_member(const In& v, LockAngleResult& L) {
  LockConfiguration m;
  m.angle_index = angle_index(L, v["angle_deg"].num());
  m.q = rad_vector(v["configuration_deg"]);
  m.motion = rad(v["motion_deg"]);
  m.time = v["time_s"].num();
  m.ikpi = v["ikpi"].num();
  m.pareto = v["pareto"].boolean();
  m.in_b = true;
  (void)v["volume_m3"].num(), (void)v["reachable"].boolean();  // its angle's candidate's
  const auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
  for (std::size_t i = 0; i < L.set_a.size(); ++i) {
    const LockConfiguration& o = L.set_a[i];
    if (o.angle_index == m.angle_index && o.q.size() == m.q.size() && o.q == m.q && same(o.motion, m.motion) &&
        same(o.time, m.time) && same(o.ikpi, m.ikpi) && o.pareto == m.pareto)
      return static_cast<int>(i);
  }
  L.set_a.push_back(m);
  return static_cast<int>(L.set_a.size()) - 1;
}

void read_lock(const In& v, LockAngleResult& L) {
  L.ok = v["ok"].boolean();
  L.message = v["message"].str();
  L.locked = v["failed_joint"].joint();
  L.set_a_count = v["set_a_count"].int32();
  L.set_b_count = v["set_b_count"].int32();
  L.set_c_count = v["set_c_count"].int32();
  L.set_a_colliding = v["set_a_colliding"].int32();
  L.set_b_colliding = v["set_b_colliding"].int32();
  L.set_a_families = v["set_a_families"].int32();
  L.set_a_samples = v["set_a_samples"].int32();
  read_thresholds(v["thresholds"], L);
  // set C first: the sweep's angles and the members of the tied ones
  const In cs = v["candidates"];
  for (std::size_t i = 0; i < cs.size(); ++i) {
    LockCandidate c;
    c.angle_deg = cs[i]["angle_deg"].num();
    c.angle = L.angles[angle_index(L, c.angle_deg)];
    c.volume = cs[i]["volume_m3"].num();
    c.volume_std = cs[i]["volume_std_m3"].num();
    c.volumes = cs[i]["volumes_m3"].nums();
    const long long nb = cs[i]["b_configurations"].integer();
    if (nb < 0 || nb > L.set_b_count) cs[i]["b_configurations"].fail("not between 0 and set_b_count");
    c.configurations.resize(static_cast<std::size_t>(nb), -1);
    c.tied = cs[i]["tied"].boolean();
    c.reachable = cs[i]["reachable"].boolean();
    c.best_ikpi = cs[i]["best_ikpi"].num();
    L.candidates.push_back(std::move(c));
  }
  {
    const In tied = L.ok ? v["tied_configurations"] : v;
    std::size_t next = 0;
    for (auto& c : L.candidates)
      for (int& m : c.configurations) {
        if (L.ok && c.tied) {
          if (next >= tied.size()) tied.fail("fewer members than the tied candidates' b_configurations");
          m = read_member(tied[next++], L);
        } else {  // not written: a placeholder member at its angle
          LockConfiguration p;
          p.angle_index = angle_index(L, c.angle_deg);
          p.in_b = true;
          L.set_a.push_back(p);
          m = static_cast<int>(L.set_a.size()) - 1;
        }
      }
  }
  if (L.ok) {
    const In ch = v["choice"];
    L.rule = ch["rule"].str() == "ikpi" ? ChooseRule::Ikpi : ChooseRule::Nearest;
    L.from_braked = ch["from_post_brake"].boolean();
    L.motion_from = rad_vector(ch["motion_from_deg"]);
    L.reachable_bands_given = ch["reachable_bands_given"].boolean();
    L.chose_unreachable = ch["chose_unreachable"].boolean();
    L.best_configuration = read_member(ch["winner"], L);
    L.other_rule_configuration = read_member(ch["other_rule"], L);
    const In pa = ch["pareto"];
    for (std::size_t i = 0; i < pa.size(); ++i) L.pareto.push_back(read_member(pa[i], L));
    const double best = v["best_angle_deg"].num();
    for (std::size_t i = 0; i < L.candidates.size() && L.best < 0; ++i)
      if (L.candidates[i].angle_deg == best) L.best = static_cast<int>(i);
    if (L.best < 0) v["best_angle_deg"].fail("not one of the candidates' angles");
    L.best_angle = L.candidates[L.best].angle;
    L.best_q = rad_vector(v["best_configuration_deg"]);
    read_indices(v["best_indices"], L.set_a[L.best_configuration].indices);
    L.set_a[L.best_configuration].ikpi = v["best_ikpi"].num();
  }
  const In g = v["grid"];
  L.grid.origin = g["origin"].vec3();
  L.grid.cell = g["cell"].num();
  const In sh = g["shape"];
  if (sh.size() != 3) sh.fail("expected 3 integers");
  for (int a = 0; a < 3; ++a) L.grid.shape[a] = sh[a].integer();
  L.samples = v["samples"].integer();
  L.seeds = v["seeds"].int32();
  const In cv = v["convergence"];
  for (std::size_t i = 0; i < cv.size(); ++i)
    L.convergence.push_back({cv[i]["samples"].integer(), cv[i]["best_volume_m3"].num(), grid_angle(L, cv[i]["best_angle_deg"])});
  const In bi = v["best_by_index"];
  int* best_by[] = {&L.best_by_w, &L.best_by_kappa, &L.best_by_s};
  const char* names[] = {"manipulability", "condition_number", "min_singular_value"};
  if (bi.has(names[0]))
    for (int k = 0; k < 3; ++k) {
      LockConfiguration m;
      m.angle_index = angle_index(L, bi[names[k]]["angle_deg"].num());
      read_indices(bi[names[k]], m.indices);
      L.set_a.push_back(m);
      *best_by[k] = static_cast<int>(L.set_a.size()) - 1;
    }
  const In t = v["timings_s"];
  L.time_ik = t["ik_s"].num();
  L.time_volume = t["volume_s"].num();
  L.time_total = t["total_s"].num();
}

// ---- adjustment ------------------------------------------------------------------------------
void read_active_limits(const In& v, ActiveLimits& L) {
  L.velocity = rad(v["max_velocity_deg_s"]);
  L.acceleration = rad(v["max_acceleration_deg_s2"]);
  L.torque = v["max_torque_nm"].num(0.0);
  L.velocity_source = v["velocity_source"].str();
  L.acceleration_source = v["acceleration_source"].str();
}

void read_adjustment(const In& v, AdjustmentResult& a, const MotionLimits& limits) {
  PassiveResult& P = a.passive;
  PassiveOptions& o = a.passive_options;
  a.limits = limits;
  a.failed = v["failed_joint"].joint();
  P.controller = v["controller"].str();
  a.active_joint = v["active_joint"].str();
  a.active = v["active_joint"].joint();
  a.axis_relation = v["axis_relation"].str();
  a.active_spec = v["active_spec"].str();
  a.decision = v["decision"].str();
  const In act = v["active_joints"];
  if (act.size() > 1)
    for (std::size_t i = 0; i < act.size(); ++i) P.active_joints.push_back(act[i].joint());
  if (v.has("ocp")) {
    const In s = v["ocp"];
    P.solver_status = s["solver_status"].str();
    P.solver_iterations = s["iterations"].int32();
    P.solve_seconds = s["solve_cpu_s"].num();
    P.warm_started = s["warm_started"].boolean();
  }
  const In at = v["attempts"];
  for (std::size_t i = 0; i < at.size(); ++i) {
    ActiveAttempt t;
    t.controller = at[i]["controller"].str();
    t.active = at[i]["active_joint"].joint();
    if (at[i].has("active_joints"))
      for (std::size_t k = 0; k < at[i]["active_joints"].size(); ++k) t.joints.push_back(at[i]["active_joints"][k].joint());
    t.reached = at[i]["reached"].boolean();
    t.passive_settle_time = at[i]["passive_settle_time_s"].num();
    t.closest = rad(at[i]["closest_deg"]);
    t.message = at[i]["message"].str();
    a.attempts.push_back(std::move(t));
  }
  a.bands = read_bands(v["reachable_bands"]);
  o.gains.omega_n = v["omega_n"].num();
  o.gains.zeta = v["zeta"].num();
  (void)v["kp"].num(), (void)v["kd"].num();  // the gains'
  P.friction = v["friction"].num();
  o.dt = v["dt_s"].num();
  a.q_failure = rad_vector(v["q_failure_deg"]);
  a.dq_failure = rad_vector(v["dq_failure_deg_s"]);
  if (a.active < 0 || a.active >= a.q_failure.size()) v["active_joint"].fail("not a joint of q_failure_deg");
  P.settled = v["settled"].boolean();
  a.target = rad(v["target_deg"]);
  P.passive_final = rad(v["passive_final_deg"]);
  P.passive_error = rad(v["passive_error_deg"]);
  P.passive_settle_time = v["passive_settle_time_s"].num();
  v["active_initial_deg"].num();  // q_failure's
  P.active_final = rad(v["active_final_deg"]);
  P.qa_star = rad(v["active_setpoint_deg"]);
  o.brake = v["brake"].str();
  P.brake_in_motion = v["brake_in_motion"].boolean();
  P.cruise_speed = rad(v["active_cruise_speed_deg_s"]);
  P.active_speed_at_brake = rad(v["active_speed_at_brake_deg_s"]);
  P.active_settle_time = v["active_settle_time_s"].num();
  P.peak_torque = v["peak_active_torque_nm"].num();
  a.q_post_brake = rad_vector_or_empty(v["post_brake_configuration_deg"]);
  const In ps = v["passive_stage"];
  P.t_end = ps["duration_s"].num();
  P.reference_duration = ps["reference_duration_s"].num();
  read_active_limits(ps["active_limits"], P.limits);
  P.peak_active_speed = times(ps["peak_velocity_ratio"].num(), P.limits.velocity);
  P.peak_active_acceleration = times(ps["peak_acceleration_ratio"].num(), P.limits.acceleration);
  (void)ps["peak_torque_nm"].num(), (void)ps["peak_torque_ratio"].num();  // peak_active_torque_nm's
  P.slowdowns = ps["slowdowns"].int32();
  P.min_coupling = ps["min_coupling"].num();
  P.peak_passive_speed = rad(ps["passive_peak_speed_deg_s"]);
  ps["passive_peak_speed_ratio"].num();  // of the limits'
  const In stop = ps["limit_stop"];
  P.stop_hits = stop["hits"].int32();
  P.first_stop_time = stop["first_time_s"].num();
  P.stop_angle = rad(stop["angle_deg"]);
  a.passive_max_ee_excursion = ps["max_ee_excursion_m"].num();
  v["passive_max_ee_excursion_m"].num();
  a.final_q_source = v["final_configuration_source"].str();
  a.final_q = rad_vector_or_empty(v["target_configuration_deg"]);
  const In hs = v["healthy_stage"];
  a.healthy_done = !hs.null();
  if (a.healthy_done) {
    HealthyResult& H = a.healthy;
    H.settled = v["stage2_settled"].boolean();
    H.settle_time = v["stage2_settle_time_s"].num();
    H.final_error = rad(v["stage2_final_error_deg"]);
    H.duration = hs["duration_s"].num();
    hs["settle_time_s"].num();
    H.series_end_as_read = hs["series_duration_s"].num();
    H.motion = rad_vector(hs["motion_deg"]);
    hs["motion_norm_deg"].num();
    H.peak_velocity_ratio = hs["peak_velocity_ratio"].num();
    H.peak_acceleration_ratio = hs["peak_acceleration_ratio"].num();
    H.peak_torque_ratio = hs["peak_torque_ratio"].num();
    const std::vector<double> pt = hs["peak_torque_nm"].nums();
    for (int i = 0; i < static_cast<int>(pt.size()); ++i)
      if (i != a.failed) H.free_joints.push_back(i), H.peak_torque.push_back(pt[i]);
    H.slowdowns = hs["slowdowns"].int32();
    H.max_ee_excursion = hs["max_ee_excursion_m"].num();
    v["healthy_max_ee_excursion_m"].num();
  }
  a.max_ee_excursion = v["max_ee_excursion_bound_m"].num(INFINITY);
  const In bh = v["brake_hold"];  // the failed joint's brake (null torque: none given)
  a.brake_torque = bh["brake_torque_nm"].num(0);
  a.brake_torque_source = bh["brake_torque_source"].str();
  a.peak_holding_torque = bh["peak_holding_torque_nm"].num();
  a.peak_holding_stage = bh["peak_stage"].str();
  a.peak_holding_time = bh["peak_time_s"].num();
  a.holding_torque_ratio = bh["ratio"].num();
  a.passive_holding_torque = bh["passive_stage_nm"].num();
  a.healthy.peak_holding_torque = bh["healthy_stage_nm"].num();
  a.ee_position_error = v["ee_position_error_m"].num();
  a.ee_attitude_error = v["ee_attitude_error_rad"].num();
  a.q_final = rad_vector_or_empty(v["final_configuration_deg"]);
  a.status = v["status"].int32();
  a.message = v["message"].str();
}

// ---- map, paths, trajectories ----------------------------------------------------------------
void read_map(const In& v, DwwikpMap& m) {
  try {
    m.mode = parse_map_mode(v["mode"].str());
  } catch (const InputError& e) {
    v["mode"].fail(e.what());
  }
  m.grid.origin = v["origin"].vec3();
  m.grid.cell = v["cell"].num();
  const In sh = v["shape"];
  if (sh.size() != 3) sh.fail("expected 3 integers");
  for (int a = 0; a < 3; ++a) m.grid.shape[a] = sh[a].integer();
  (void)v["box"].nums();  // origin and shape's
  if (v["cells"].integer() != m.grid.size()) v["cells"].fail("not the product of shape");
  m.reachable_as_read = v["reachable_cells"].integer();
  m.continuum_cells = v["continuum_cells"].integer();
  if (v.has("collision_cells")) m.collision_cells_as_read = v["collision_cells"].integer();
  m.samples = v["samples"].integer();
  (void)v["coverage_ratio"].num();  // samples / cells
  const std::vector<double> bb = v["sample_bbox"].nums();
  if (bb.size() != 6) v["sample_bbox"].fail("expected 6 numbers");
  m.sample_lo = {bb[0], bb[1], bb[2]}, m.sample_hi = {bb[3], bb[4], bb[5]};
  const In r = v["ranges"];
  IndexRange* ranges[] = {&m.normalization.manipulability, &m.normalization.condition_number,
                          &m.normalization.min_singular_value};
  const char* names[] = {"manipulability", "condition_number", "min_singular_value"};
  for (int k = 0; k < 3; ++k) {
    const std::vector<double> lohi = r[names[k]].nums();
    if (lohi.size() != 2) r[names[k]].fail("expected [lo, hi]");
    ranges[k]->lo = lohi[0], ranges[k]->hi = lohi[1];
  }
  try {
    m.normalization.kappa_scale = parse_kappa_scale(r["kappa_scale"].str());
  } catch (const InputError& e) {
    r["kappa_scale"].fail(e.what());
  }
  (void)v["kappa_scale"].str();  // ranges.kappa_scale
  if (m.mode == MapMode::FixedAttitudeBranch) {
    const In b = v["branch"];
    BranchInfo& B = m.branch;
    const In sc = b["start_cell"];
    if (sc.size() != 3) sc.fail("expected 3 integers");
    B.start_cell = m.grid.flat(sc[0].integer(), sc[1].integer(), sc[2].integer());
    B.start_distance = rad(b["start_distance_deg"]);
    B.start_continued = b["start_continued"].boolean();
    B.max_step = rad(b["max_step_deg"]);
    B.rejected_steps = b["rejected_steps"].integer();
    B.rejected_seams = b["rejected_seams"].integer();
    B.per_cell = b["solver"].str() == "per-cell";
  }
}

void read_plan(const In& v, PlanResult& p) {
  p.planner = v["planner"].str();
  p.found = v["found"].boolean();
  p.status = v["status"].str();
  const In w = v["waypoints"];
  for (std::size_t i = 0; i < w.size(); ++i) p.waypoints.push_back(w[i].vec3());
  (void)v["num_waypoints"].integer();  // waypoints' count
  p.raw_waypoints = v["raw_waypoints"].integer();
  p.length_m = v["length_m"].num();
  p.cost = v["cost"].num();
  p.search_cost = v["search_cost"].num();
  p.min_ikpi = v["min_ikpi"].num();
  p.mean_ikpi = v["mean_ikpi"].num();
  p.cells_passed = v["cells_passed"].integer();
  p.cells_below_u_min = v["cells_below_u_min"].integer();
  p.cells_unreachable = v["cells_unreachable"].integer();
  p.expansions = v["expansions"].integer();
  p.state_bytes_per_cell = v["state_bytes_per_cell"].num();
  p.time_s = v["time_s"].num();
  p.reduce_time_s = v["reduce_time_s"].num();
  if (v.has("joint_path_deg")) {
    const In jp = v["joint_path_deg"];
    for (std::size_t i = 0; i < jp.size(); ++i) p.joint_path.push_back(rad_vector(jp[i]));
  }
  const In q = v["request"];
  PlanRequest& R = p.request;
  R.start = q["start"].vec3();
  R.goal = q["goal"].vec3();
  R.r = q["r"].num();
  R.u_min = q["u_min"].num();
  R.reduce = q["reduce"].boolean();
  R.corner_cutting = q["corner_cutting"].boolean();
  R.seed = static_cast<std::uint64_t>(q["seed"].integer());
  R.time_limit = q["time_limit_s"].num();
  R.memory_cap = q["memory_cap_bytes"].num();
  for (const auto& [k, val] : q["params"].items()) R.params[k] = val.str();
}

void read_trajectory(const In& v, Trajectory& x) {
  x.ok = v["ok"].boolean();
  x.message = v["message"].str();
  x.duration = v["duration_s"].num();
  x.samples_as_read = v["samples"].integer();
  x.max_path_error = v["max_path_error_m"].num();
  x.options.path_tolerance = v["path_tolerance_m"].num();
  x.max_attitude_error = v["max_attitude_error_rad"].num();
  x.max_velocity_ratio = v["max_velocity_ratio"].num();
  x.max_acceleration_ratio = v["max_acceleration_ratio"].num();
  x.max_torque_ratio = v["max_torque_ratio"].num();
  x.slowdowns = v["slowdowns"].int32();
  x.dense_points = v["dense_points"].int32();
  v["flight_time_s"].num();  // duration_s
  x.time_law_duration = v["time_law_s"].num();
  v["ratio_to_time_law"].num();
  x.lower_bound = v["rest_to_rest_lower_bound_s"].num();
  x.corners_blended = v["corners"].str() == "blend";
  x.joint_path = v["follows"].str() == "joint_path";
}

}  // namespace

SummaryFile parse_summary(const std::string& text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": not valid JSON: " + e.what());
  }
  const In s(root, "", &where);
  if (!root.IsMap()) throw InputError(where + ": not a summary.json (expected a JSON object)");
  if (!root["summary_version"])  // before the reader existed, summary.json had no version
    throw InputError(where + ": field 'summary_version': missing: a summary.json written by a freeswing from before "
                     "summary files were versioned cannot be read back; treat the scenario again to report it");
  const long long version = s["summary_version"].integer();
  if (version != kSummaryVersion)
    s["summary_version"].fail("this freeswing reads version " + std::to_string(kSummaryVersion) + ", the file is version " +
                              std::to_string(version));
  SummaryFile out;
  TreatmentResult& r = out.result;
  Scenario& sc = r.scenario;
  sc.path = where;
  sc.name = s["scenario"].str();
  r.robot_name = s["robot"].str();
  r.reach = s["reach_m"].num();
  r.failed = s["failed_joint"].joint();
  const std::string status = s["status"].str();
  if (status != "done" && status != "infeasible") s["status"].fail("expected done or infeasible, got '" + status + "'");
  r.outcome = status == "done" ? Outcome::Done : Outcome::Infeasible;
  r.status = s["exit_code"].int32();
  const std::string stage = s["stage"].str();
  const Stage stages[] = {Stage::StateAtFailure, Stage::LockAngle, Stage::Adjustment, Stage::Healthy,
                          Stage::Map, Stage::Planning, Stage::Trajectory};
  const auto st = std::find_if(std::begin(stages), std::end(stages), [&](Stage x) { return stage == to_string(x); });
  if (st == std::end(stages)) s["stage"].fail("unknown stage '" + stage + "'");
  r.stage = *st;
  r.message = s["message"].str();
  sc.q_at_failure = rad_vector(s["q_at_failure_deg"]);
  sc.failed_joint = "J" + std::to_string(r.failed + 1);
  const In pose = s["pose_at_failure"];
  r.pose_at_failure.p = pose["position_m"].vec3();
  for (int i = 0; i < 3; ++i) r.pose_at_failure.R.row(i) = pose["rotation"][i].vec3().transpose();
  if (!s["gravity_m_s2"].null()) sc.gravity = s["gravity_m_s2"].vec3(), r.gravity = *sc.gravity;
  if (s.has("limits")) {
    const In L = s["limits"];
    r.limits.velocity = rad_vector(L["max_velocity_deg_s"]);
    r.limits.acceleration = rad_vector(L["max_acceleration_deg_s2"]);
    const std::vector<double> t = L["max_torque_nm"].nums();
    r.limits.torque = Eigen::VectorXd::Zero(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) r.limits.torque(i) = std::isfinite(t[i]) ? t[i] : 0.0;
    r.limits.velocity_source = L["velocity_source"].strs();
    r.limits.acceleration_source = L["acceleration_source"].strs();
  }
  read_collision(s["collision"], r.collision);
  sc.obstacles = r.collision.obstacles;

  const In la = s["lock_angle"];
  read_lock(la, r.lock);
  r.unrestricted_best_angle = grid_angle(r.lock, la["unrestricted_best_angle_deg"]);
  r.lock_note = la["note"].str();
  if (!la["reachable_range_deg"].null()) {
    const std::vector<double> rr = la["reachable_range_deg"].nums();
    if (rr.size() != 2) la["reachable_range_deg"].fail("expected [lo, hi]");
    r.reach_lo = rad(rr[0]), r.reach_hi = rad(rr[1]);
  }
  r.adjustment.bands = read_bands(la["reachable_bands"]);

  if (s.has("adjustment")) {
    read_adjustment(s["adjustment"], r.adjustment, r.limits);
    r.max_ee_excursion = r.adjustment.max_ee_excursion;
    r.active_joint = r.adjustment.active_joint;
    r.axis_relation = r.adjustment.axis_relation;
    r.q_final = r.adjustment.q_final;
    if (r.adjustment.passive.controller.empty()) s["adjustment"]["controller"].fail("empty (no controller ran)");
  } else {
    out.absent.push_back("adjustment");
  }
  if (s.has("map")) {
    read_map(s["map"], r.map);
    r.lock_angle = grid_angle(r.lock, s["map"]["locked_angle_deg"]);
  } else {
    out.absent.push_back("map");
  }
  const In tasks = s["tasks"];
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const In t = tasks[i];
    TaskResult T;
    T.name = t["name"].str();
    T.ok = t["ok"].boolean();
    T.message = t["message"].str();
    T.start = t["start"].vec3();
    T.goal = t["goal"].vec3();
    sc.planning.r = t["r"].num();
    sc.planning.u_min = t["u_min"].num();
    sc.planning.reduce = t["reduced"].boolean();
    sc.planning.corner_cutting = t["corner_cutting"].boolean();
    read_plan(t["path"], T.main);
    read_plan(t["path_unreduced"], T.main_raw);
    T.replanned_around = t["replanned_around"].strs();
    const In cmp = t["compare"];
    for (std::size_t k = 0; k < cmp.size(); ++k) read_plan(cmp[k], T.compare.emplace_back());
    read_trajectory(t["trajectory"], T.trajectory);
    T.collision_pair = read_check(t["trajectory"]["collision"], T.collision);
    r.tasks.push_back(std::move(T));
  }
  bool after = false;
  for (const auto& [name, t] : s["stage_times_s"].items()) {
    if (name == "total") {
      after = true;
      t.num();
      continue;
    }
    (after ? out.after_total : r.stage_times).emplace_back(name, t.num());
  }
  if (!after) (void)s["stage_times_s"]["total"];  // fails: missing
  out.absent.insert(out.absent.end(), {"series (the CSV files)", "map layers (map.npz)", "robot file",
                                       "set A beyond the members written", "mesh obstacles' triangles"});
  return out;
}

SummaryFile read_summary(const std::string& path) {
  return parse_summary(detail::read_input_file(path, "summary.json", kSummaryBytes), path);
}

}  // namespace freeswing
