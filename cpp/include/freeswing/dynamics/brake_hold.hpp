#pragma once
// The torque a braked joint's brake must hold (docs/dynamics.md, "The brake's holding torque").
// Once the failed joint b is braked, its own rate and acceleration are zero while the other
// joints still move (the active joints coming to rest after a brake in motion, then the
// healthy-joint stage). The brake then supplies the joint's row of the whole arm's inverse
// dynamics,
//   τ_b(t) = [M(q) q̈ + h(q, q̇)]_b   with q̇_b = q̈_b = 0   (h: Coriolis, centrifugal and gravity),
// and it holds only while |τ_b| stays within the torque the robot file (or the scenario) gives.
#include <Eigen/Dense>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <cmath>

#include "freeswing/core/robot.hpp"

namespace freeswing {

// τ_b by KDL's recursive Newton-Euler on the whole chain, its buffers allocated once.
class BrakeHold {
 public:
  BrakeHold(const Robot& robot, int braked, const Eigen::Vector3d& gravity = Eigen::Vector3d::Zero());
  // q, dq, ddq: every joint (n entries); the braked joint's rate and acceleration are taken as zero.
  double torque(const double* q, const double* dq, const double* ddq);
  int braked() const { return braked_; }

 private:
  int n_, braked_;
  KDL::ChainIdSolver_RNE rne_;
  KDL::JntArray q_, dq_, ddq_, tau_;
  KDL::Wrenches fext_;
};

// The largest |τ_b| met over a stage, and when.
struct HoldPeak {
  double torque = NAN;  // N·m, max |τ_b| (NaN: no sample)
  double time = NAN;    // s, within the stage
  void add(double t, double tau) {
    if (!(std::abs(tau) <= torque)) torque = std::abs(tau), time = t;  // NaN-safe: the first sample sets it
  }
};

}  // namespace freeswing
