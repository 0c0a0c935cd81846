#include "freeswing/core/motion_profile.hpp"

#include <algorithm>
#include <cmath>

#include "freeswing/core/error.hpp"

namespace freeswing {

RampProfile RampProfile::plan(double x0, double v0, double x1, double v_max, double a_max) {
  require(std::isfinite(x0) && std::isfinite(v0) && std::isfinite(x1), "profile: positions and speed must be finite");
  require(std::isfinite(v_max) && v_max > 0 && std::isfinite(a_max) && a_max > 0,
          "profile: speed and acceleration limits must be finite and > 0");
  RampProfile p;
  p.x0_ = x0, p.v0_ = v0;
  const double d = x1 - x0, stop = v0 * std::abs(v0) / (2 * a_max);
  // Direction of the motion after any initial braking: toward x1 from where v0 alone would stop.
  const double rest = d - stop;
  const double scale = std::max({1.0, std::abs(d), std::abs(stop)});
  if (std::abs(rest) <= 1e-15 * scale) {  // braking at a_max lands exactly on x1
    p.dt_[2] = std::abs(v0) / a_max;
    p.acc_[2] = v0 > 0 ? -a_max : a_max;
  } else {
    const double s = rest > 0 ? 1.0 : -1.0, D = s * d, u0 = s * v0;  // normalized: move forward
    double up;
    if (u0 > v_max) {
      up = v_max;
    } else {
      up = std::min(v_max, std::sqrt(a_max * D + 0.5 * u0 * u0));
    }
    const double d1 = (up * up - u0 * u0) / (2 * (up >= u0 ? a_max : -a_max));  // signed distance of phase 1
    const double d3 = up * up / (2 * a_max);
    const double cruise = std::max(0.0, D - d1 - d3);
    p.dt_[0] = std::abs(up - u0) / a_max;
    p.acc_[0] = s * (up >= u0 ? a_max : -a_max);
    p.dt_[1] = up > 0 ? cruise / up : 0.0;
    p.acc_[1] = 0;
    p.dt_[2] = up / a_max;
    p.acc_[2] = -s * a_max;
  }
  p.T_ = p.dt_[0] + p.dt_[1] + p.dt_[2];
  // Peak speed: the largest |v| at a phase boundary.
  double v = v0;
  p.v_peak_ = std::abs(v0);
  for (int k = 0; k < 3; ++k) {
    v += p.acc_[k] * p.dt_[k];
    p.v_peak_ = std::max(p.v_peak_, std::abs(v));
  }
  return p;
}

double RampProfile::end() const {
  double x, v, a;
  at(T_, x, v, a);
  return x;
}

void RampProfile::at(double t, double& x, double& v, double& a) const {
  const bool after = t >= T_;
  t = std::clamp(t, 0.0, T_);
  x = x0_, v = v0_, a = 0;
  for (int k = 0; k < 3; ++k) {
    const double h = std::min(t, dt_[k]);
    if (dt_[k] > 0 && t <= dt_[k]) a = acc_[k];
    x += v * h + 0.5 * acc_[k] * h * h;
    v += acc_[k] * h;
    t -= h;
    if (t <= 0) break;
  }
  if (after) a = 0, v = 0;  // at rest after the end (v is 0 there up to rounding)
}

SyncedMove::SyncedMove(const Eigen::VectorXd& q0, const Eigen::VectorXd& delta, const Eigen::VectorXd& v_max,
                       const Eigen::VectorXd& a_max)
    : q0_(q0), delta_(delta) {
  require(q0.size() == delta.size() && v_max.size() == delta.size() && a_max.size() == delta.size(),
          "synced move: sizes differ");
  double sv = INFINITY, sa = INFINITY;
  for (int i = 0; i < delta.size(); ++i) {
    const double d = std::abs(delta(i));
    if (d == 0) continue;
    sv = std::min(sv, v_max(i) / d);
    sa = std::min(sa, a_max(i) / d);
  }
  if (std::isfinite(sv)) s_ = RampProfile::plan(0, 0, 1, sv, sa);
}

void SyncedMove::at(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq) const {
  double s = 0, sd = 0, sdd = 0;
  if (s_.duration() > 0) s_.at(t, s, sd, sdd);
  else s = 1;  // nothing to move
  q = q0_ + s * delta_;
  dq = sd * delta_;
  ddq = sdd * delta_;
}

}  // namespace freeswing
