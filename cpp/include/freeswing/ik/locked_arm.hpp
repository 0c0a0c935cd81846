#pragma once
// The (n−1)-DOF arm with one joint locked (braked): the KDL chain with that joint made Fixed at
// its lock angle, so KDL fuses the two links beside it (paper §3.2.2). Dynamics from
// KDL::ChainDynParam with solver and buffers preallocated (no allocation per evaluation).
#include <Eigen/Dense>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <memory>
#include <vector>

#include "freeswing/core/robot.hpp"

namespace freeswing {

using VecJ = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
using MatJ = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;

class LockedArm {
 public:
  LockedArm(const Robot& robot, int locked, double angle,
            const Eigen::Vector3d& gravity = Eigen::Vector3d::Zero());
  LockedArm(const LockedArm&) = delete;
  LockedArm& operator=(const LockedArm&) = delete;

  int dof() const { return dof_; }
  int locked() const { return locked_; }
  double angle() const { return angle_; }
  const std::vector<int>& free_joints() const { return free_; }  // 0-based robot indices
  const KDL::Chain& chain() const { return *chain_; }

  // Full configuration from the free joints' angles (the locked one at its angle).
  Eigen::VectorXd full(const double* qf) const;

  // M, h (Coriolis/centrifugal) and g of the free joints; no allocation.
  void evaluate(const double* qf, const double* dqf, MatJ& M, VecJ& h, VecJ& g);
  double kinetic_energy(const double* qf, const double* dqf);

 private:
  int dof_ = 0, locked_ = 0;
  double angle_ = 0;
  std::vector<int> free_;
  std::unique_ptr<KDL::Chain> chain_;
  std::unique_ptr<KDL::ChainDynParam> dyn_;
  bool has_gravity_ = false;
  KDL::JntArray q_, dq_, c_, g_;
  KDL::JntSpaceInertiaMatrix H_;
};

}  // namespace freeswing
