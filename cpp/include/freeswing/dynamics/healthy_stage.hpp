#pragma once
// Healthy-joint stage (docs/method.md §5 end, paper §3.2.2): the failed joint is braked at its angle, the
// two links beside it are one body (LockedArm), and the n−1 healthy joints move from where the
// passive stage left them to the final configuration along a planned motion: one synchronised
// rest-to-rest move in joint space (straight line, differences taken the short way within the
// joint limits, every joint starting and stopping together), timed within every joint's speed
// and acceleration limits, tracked by computed torque τ = M(q̈ref + Kd ė + Kp e) + h + g (q̈ref:
// the reference's mean acceleration over each control step), and slowed down until the
// simulated speeds and accelerations, and the torque where the robot file gives limits, stay
// within them.
#include <Eigen/Dense>
#include <vector>

#include "freeswing/core/joint_limits.hpp"
#include "freeswing/dynamics/underactuated.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

struct HealthyOptions {
  PdGains gains;                      // tracking feedback around the reference
  double dt = 1e-3;
  // done, after the reference, when every |e| < tol_q (0.001°: the end-effector comes back within
  // ~0.2 mm on 10 m arms) …
  double tol_q = 0.001 * kRadPerDeg;
  double tol_v = 0.005 * kRadPerDeg;  // … and every |q̇| < tol_v
  double t_max = 300;                 // s, after the end of the reference
  double record_dt = 0.05;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  MotionLimits limits;                // n() == 0: motion_limits(robot)
  double limit_margin = 0.995;        // the reference is planned at this fraction of each limit
  // The end-effector excursion is measured from this point (m; NaN: FK of q_start).
  Eigen::Vector3d excursion_from = Eigen::Vector3d::Constant(NAN);
};

struct HealthyResult {
  // Non-empty: the motion cannot be flown within the limits (why: a finding, not bad input);
  // the rest is the last attempt's, settled false.
  std::string refusal;
  bool settled = false;
  double settle_time = NAN;       // s
  double final_error = NAN;       // rad, max |q − final_q| over the healthy joints at the end
  Eigen::VectorXd q_reached;      // full configuration at the end (locked joint at its angle)
  Eigen::VectorXd motion;         // rad, commanded joint motion (short way; 0 for the locked joint)
  double duration = 0;            // s, of the reference
  int slowdowns = 0;              // re-plans at lower acceleration to meet the limits
  // Against the limits, on the simulation (every step): max over joints of |q̇|/v_max,
  // |q̈|/a_max and |τ|/τ_max (NaN: no torque limit given).
  double peak_velocity_ratio = 0, peak_acceleration_ratio = 0, peak_torque_ratio = NAN;
  std::vector<double> peak_torque;  // N·m per healthy joint (order of free_joints)
  std::vector<int> free_joints;     // 0-based
  // The locked joint's brake (brake_hold.hpp): the largest |τ| it holds, the locked row of the
  // whole arm's inverse dynamics at every simulation step (the healthy joints' accelerations
  // under the held torque), and when.
  double peak_holding_torque = NAN;  // N·m
  double peak_holding_time = NAN;    // s
  double max_ee_excursion = 0;      // m, largest end-effector distance from excursion_from
  std::vector<double> t;            // recorded times
  std::vector<double> Q;            // recorded full configurations, row-major (len(t) × n)
  std::vector<double> excursion;    // recorded end-effector distance from excursion_from (m)
  double series_end_as_read = NAN;  // s, t's last value, read back from summary.json (t is not in it)
};

// q_start: full configuration at the start, at rest (the locked joint's entry is its lock
// angle); final_q: full target configuration (its locked entry is ignored).
HealthyResult adjust_healthy(const Robot& robot, int locked, double lock_angle,
                             const Eigen::VectorXd& q_start, const Eigen::VectorXd& final_q,
                             const HealthyOptions& o);

}  // namespace freeswing
