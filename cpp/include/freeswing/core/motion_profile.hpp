#pragma once
// Minimum-time motion profiles with bounded speed and acceleration (piecewise-constant
// acceleration: accelerate, cruise, decelerate), the timing law of every commanded motion.
#include <Eigen/Dense>

namespace freeswing {

// One coordinate from x0 moving at v0 to rest at x1, |v| <= v_max and |a| <= a_max, in minimum
// time. v0 may point away from x1 (the profile turns round) or exceed v_max (it first slows down:
// the only part over the speed limit, and unavoidable).
class RampProfile {
 public:
  RampProfile() = default;
  static RampProfile plan(double x0, double v0, double x1, double v_max, double a_max);
  double duration() const { return T_; }
  double start() const { return x0_; }
  double end() const;
  // Position, speed and acceleration at t (clamped to [0, duration]).
  void at(double t, double& x, double& v, double& a) const;
  double peak_speed() const { return v_peak_; }

 private:
  double x0_ = 0, v0_ = 0, T_ = 0, v_peak_ = 0;
  double dt_[3] = {0, 0, 0}, acc_[3] = {0, 0, 0};
};

// A synchronised rest-to-rest joint move along the straight line q0 + s·Δ, s: 0 → 1 on one
// RampProfile whose speed and acceleration are the largest every joint allows
// (ṡ ≤ min v_max,i/|Δi|, s̈ ≤ min a_max,i/|Δi|): every joint starts and stops together and the
// slowest joint sets the pace.
class SyncedMove {
 public:
  SyncedMove() = default;
  SyncedMove(const Eigen::VectorXd& q0, const Eigen::VectorXd& delta, const Eigen::VectorXd& v_max,
             const Eigen::VectorXd& a_max);
  double duration() const { return s_.duration(); }
  void at(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq) const;
  const Eigen::VectorXd& delta() const { return delta_; }

 private:
  Eigen::VectorXd q0_, delta_;
  RampProfile s_;
};

}  // namespace freeswing
