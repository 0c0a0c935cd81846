#pragma once
// Fixed-step RK4 simulation (default 1 ms) of the reduced active/passive model and of the
// (n−1)-DOF arm with the failed joint locked. Viscous friction −μ q̇p on the passive joint.
// Both states carry the work integrals so the energy balance can be checked:
//   ΔKE = ∫τ·q̇ dt − ∫μ q̇p² dt.
#include <Eigen/Dense>

#include "freeswing/ik/locked_arm.hpp"
#include "freeswing/dynamics/reduced_model.hpp"

namespace freeswing {

// [qa, qp, dqa, dqp, ∫τa·q̇a dt, ∫μ q̇p² dt]
using ReducedState = Eigen::Matrix<double, 6, 1>;

class ReducedSim {
 public:
  ReducedSim(const ReducedModel& model, double friction, double dt = 1e-3);
  const ReducedModel& model() const { return model_; }
  double friction() const { return mu_; }
  double dt() const { return dt_; }
  // ẋ for active torque tau; braked: the passive joint is held (q̈p = 0, its velocity is zero).
  ReducedState derivative(const ReducedState& x, double tau, bool braked) const;
  // One RK4 step with tau held over it. Allocation-free.
  void step(ReducedState& x, double tau, bool braked) const;
  double kinetic_energy(const ReducedState& x) const {
    return model_.kinetic_energy(x(0), x(1), x(2), x(3));
  }

 private:
  const ReducedModel& model_;
  double mu_, dt_;
};

// [q (d), q̇ (d), ∫τ·q̇ dt] of the free joints of a LockedArm.
using ArmState = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kMaxJoints + 1, 1>;

class LockedArmSim {
 public:
  LockedArmSim(LockedArm& arm, double dt = 1e-3) : arm_(arm), dt_(dt) {}
  LockedArm& arm() { return arm_; }
  double dt() const { return dt_; }
  ArmState derivative(const ArmState& x, const VecJ& tau);
  void step(ArmState& x, const VecJ& tau);

 private:
  LockedArm& arm_;
  double dt_;
  MatJ M_;
  VecJ h_, g_;
};

}  // namespace freeswing
