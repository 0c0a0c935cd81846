#pragma once
// Forward kinematics and the geometric Jacobian (base frame, rows [v; ω], reference point at
// the end-effector origin). Two implementations: KDL's solvers (the reference) and a fixed-size
// Eigen kernel for hot loops that allocates nothing and agrees with KDL to 1e-12.
#include <Eigen/Dense>

#include "freeswing/core/robot.hpp"

namespace freeswing {

using JacobianMat = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxJoints>;

struct Frame {  // a rigid transform as rotation + translation: cheaper than a 4×4 in kernels
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix4d matrix() const;
};

// Fast kernels (q has robot.n() entries, not checked).
Frame fk(const Robot& robot, const double* q);
Eigen::Vector3d position(const Robot& robot, const double* q);
// Jacobian and end-effector frame in one pass.
void jacobian(const Robot& robot, const double* q, JacobianMat& J, Frame* ee = nullptr);
// Joint frames 0..n: frame i (< n) is the one joint i+1 rotates about (its z = the axis);
// frame n is the end-effector. For standard DH these are the DH frames 0..n.
void joint_frames(const Robot& robot, const double* q, Frame* frames /* n+1 */);

// The rotation error ω (rad, base axes) with R_target = exp([ω]×)·R: |ω| is the angle between
// the two attitudes. The one definition used by IK, the trajectory checks and the treatment.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_target, const Eigen::Matrix3d& R);

// KDL reference implementations (allocate; for checks and one-off calls).
Frame fk_kdl(const Robot& robot, const Eigen::VectorXd& q);
Eigen::MatrixXd jacobian_kdl(const Robot& robot, const Eigen::VectorXd& q);

// Joint-space inertia matrix M(q) from KDL::ChainDynParam (zero gravity does not matter here).
Eigen::MatrixXd mass_matrix(const Robot& robot, const Eigen::VectorXd& q);

}  // namespace freeswing
