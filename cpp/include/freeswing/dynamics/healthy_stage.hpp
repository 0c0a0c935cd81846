#pragma once
// Healthy-joint stage (docs/method.md §5 end, paper §3.2.2): the failed joint is braked at its angle, the
// two links beside it are one body (LockedArm), and the n−1 healthy joints are driven to the
// final configuration by joint-space computed torque τ = M(Kp e − Kd q̇) + h + g.
#include <Eigen/Dense>
#include <vector>

#include "freeswing/dynamics/underactuated.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

struct HealthyOptions {
  PdGains gains;
  double dt = 1e-3;
  // done when every |e| < tol_q (0.001°: the end-effector comes back within ~0.2 mm on 10 m arms) …
  double tol_q = 0.001 * kRadPerDeg;
  double tol_v = 0.005 * kRadPerDeg;  // … and every |q̇| < tol_v
  double t_max = 300;
  double record_dt = 0.05;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
};

struct HealthyResult {
  bool settled = false;
  double settle_time = NAN;       // s
  double final_error = NAN;       // rad, max |q − final_q| over the healthy joints at the end
  Eigen::VectorXd q_reached;      // full configuration at the end (locked joint at its angle)
  std::vector<double> peak_torque;  // N·m per healthy joint (order of free_joints)
  std::vector<int> free_joints;     // 0-based
  std::vector<double> t;            // recorded times
  std::vector<double> Q;            // recorded full configurations, row-major (len(t) × n)
};

// q_start: full configuration at the start (the locked joint's entry is its lock angle);
// final_q: full target configuration (its locked entry is ignored).
HealthyResult adjust_healthy(const Robot& robot, int locked, double lock_angle,
                             const Eigen::VectorXd& q_start, const Eigen::VectorXd& final_q,
                             const HealthyOptions& o);

}  // namespace freeswing
