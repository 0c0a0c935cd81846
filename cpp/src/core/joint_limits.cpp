#include "freeswing/core/joint_limits.hpp"

#include <cmath>

#include "freeswing/core/error.hpp"

namespace freeswing {

namespace {

// The override for joint i (NaN = none).
double pick(const std::vector<double>& v, int i, int n, const std::string& what) {
  if (v.empty()) return NAN;
  require(v.size() == 1 || static_cast<int>(v.size()) == n,
          what + ": expected one value (all joints) or " + std::to_string(n) + " (J1..J" +
              std::to_string(n) + "), got " + std::to_string(v.size()));
  const double x = v.size() == 1 ? v[0] : v[i];
  if (v.size() == 1) require(std::isfinite(x) && x > 0, what + ": must be a finite number > 0");
  if (!std::isfinite(x) || x <= 0) return NAN;
  return x;
}

}  // namespace

void rate_limits(const Joint& J, double sv, double sa, double& v, double& a, std::string* v_src,
                 std::string* a_src) {
  // The file's limit, tightened by the scenario's; the scenario's or the default where the file
  // gives none.
  auto choose = [](double file, double scen, double dflt, std::string* src) {
    std::string s;
    double x;
    if (file > 0 && std::isfinite(scen)) s = scen < file ? "scenario" : "file", x = std::min(file, scen);
    else if (file > 0) s = "file", x = file;
    else if (std::isfinite(scen)) s = "scenario", x = scen;
    else s = "default", x = dflt;
    if (src) *src = s;
    return x;
  };
  v = choose(J.max_velocity, sv, kDefaultMaxVelocity, v_src);
  a = choose(J.max_acceleration, sa, v / kDefaultRampTime, a_src);
}

MotionLimits motion_limits(const Robot& robot, const LimitOverrides& o, const std::string& what) {
  const int n = robot.n();
  MotionLimits L;
  L.velocity.resize(n);
  L.acceleration.resize(n);
  L.torque.resize(n);
  L.brake_torque.resize(n);
  L.velocity_source.resize(n);
  L.acceleration_source.resize(n);
  L.brake_torque_source.resize(n);
  for (int i = 0; i < n; ++i) {
    const double sv = pick(o.max_velocity, i, n, what + ".max_velocity_deg_s");
    const double sa = pick(o.max_acceleration, i, n, what + ".max_acceleration_deg_s2");
    rate_limits(robot.joints()[i], sv, sa, L.velocity(i), L.acceleration(i), &L.velocity_source[i],
                &L.acceleration_source[i]);
    L.torque(i) = robot.joints()[i].max_torque;
    // The brake: the file's, lowered by the scenario's; the scenario's where the file is silent.
    const double file_brake = robot.joints()[i].brake_torque;
    const double sb = pick(o.brake_torque, i, n, what + ".brake_torque_nm");
    if (std::isfinite(sb) && (file_brake <= 0 || sb < file_brake))
      L.brake_torque(i) = sb, L.brake_torque_source[i] = "scenario";
    else if (file_brake > 0)
      L.brake_torque(i) = file_brake, L.brake_torque_source[i] = "file";
    else
      L.brake_torque(i) = 0;
  }
  return L;
}

double joint_delta(double from, double to, double lo, double hi) {
  constexpr double eps = 1e-9;
  const double two_pi = 2 * M_PI;
  // The equivalents of `to` inside [lo, hi]: to + 2πm for m in [ceil((lo − to)/2π), floor((hi − to)/2π)].
  const double m_lo = std::ceil((lo - eps - to) / two_pi), m_hi = std::floor((hi + eps - to) / two_pi);
  if (m_lo > m_hi) return to - from;
  // The one nearest `from`: m closest to (from − to)/2π, clamped to the admissible range.
  const double m = std::clamp(std::round((from - to) / two_pi), m_lo, m_hi);
  double best = to + m * two_pi - from;
  for (double k : {m - 1, m + 1})  // rounding at ±π: check the neighbours too
    if (k >= m_lo && k <= m_hi && std::abs(to + k * two_pi - from) < std::abs(best)) best = to + k * two_pi - from;
  return best;
}

Eigen::VectorXd joint_motion(const Robot& robot, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  robot.check_q(a, "q_from");
  robot.check_q(b, "q_to");
  Eigen::VectorXd d(robot.n());
  for (int i = 0; i < robot.n(); ++i)
    d(i) = joint_delta(a(i), b(i), robot.joints()[i].lower, robot.joints()[i].upper);
  return d;
}

}  // namespace freeswing
