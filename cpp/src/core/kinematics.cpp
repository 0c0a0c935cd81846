#include "freeswing/core/kinematics.hpp"

#include "freeswing/core/error.hpp"

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <cmath>

#include "core/kdl_convert.hpp"

namespace freeswing {

Eigen::Matrix4d Frame::matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = p;
  return T;
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_target, const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d Re = R_target * R.transpose();
  const double cos_t = 0.5 * (Re.trace() - 1.0);
  const Eigen::Vector3d v(Re(2, 1) - Re(1, 2), Re(0, 2) - Re(2, 0), Re(1, 0) - Re(0, 1));
  if (cos_t > 0.9) {  // small angles: asin of the skew part is accurate where acos is not
    const double s = 0.5 * v.norm();  // sin θ
    const double t = std::asin(std::min(1.0, s));
    return 0.5 * v * (s > 1e-300 ? t / s : 1.0);
  }
  const Eigen::AngleAxisd aa(Re);
  return aa.angle() * aa.axis();
}

namespace {

// F ← F · Rz(q): only the first two columns of R change.
inline void right_rot_z(Frame& F, double q) {
  const double c = std::cos(q), s = std::sin(q);
  const Eigen::Vector3d x = F.R.col(0), y = F.R.col(1);
  F.R.col(0) = c * x + s * y;
  F.R.col(1) = c * y - s * x;
}

// F ← F · P
inline void right_mul(Frame& F, const Eigen::Isometry3d& P) {
  F.p += F.R * P.translation();
  F.R = F.R * P.linear();
}

inline Frame start(const Robot& r) {
  Frame F;
  F.R = r.base().linear();
  F.p = r.base().translation();
  return F;
}

}  // namespace

Frame fk(const Robot& robot, const double* q) {
  Frame F = start(robot);
  for (int i = 0; i < robot.n(); ++i) {
    right_rot_z(F, q[i]);
    right_mul(F, robot.after(i));
  }
  return F;
}

Eigen::Vector3d position(const Robot& robot, const double* q) { return fk(robot, q).p; }

void joint_frames(const Robot& robot, const double* q, Frame* frames) {
  Frame F = start(robot);
  for (int i = 0; i < robot.n(); ++i) {
    frames[i] = F;
    right_rot_z(F, q[i]);
    right_mul(F, robot.after(i));
  }
  frames[robot.n()] = F;
}

void jacobian(const Robot& robot, const double* q, JacobianMat& J, Frame* ee) {
  const int n = robot.n();
  J.resize(6, n);
  Eigen::Matrix<double, 3, kMaxJoints> z, o;
  Frame F = start(robot);
  for (int i = 0; i < n; ++i) {
    z.col(i) = F.R.col(2);
    o.col(i) = F.p;
    right_rot_z(F, q[i]);
    right_mul(F, robot.after(i));
  }
  for (int i = 0; i < n; ++i) {
    J.block<3, 1>(0, i) = z.col(i).cross(F.p - o.col(i));
    J.block<3, 1>(3, i) = z.col(i);
  }
  if (ee) *ee = F;
}

namespace {
KDL::JntArray to_jnt(const Eigen::VectorXd& q) {
  KDL::JntArray a(q.size());
  a.data = q;
  return a;
}
}  // namespace

Frame fk_kdl(const Robot& robot, const Eigen::VectorXd& q) {
  KDL::ChainFkSolverPos_recursive solver(robot.chain());
  KDL::Frame out;
  solver.JntToCart(to_jnt(q), out);
  Frame F;
  F.R = to_eigen(out.M);
  F.p = to_eigen(out.p);
  return F;
}

Eigen::MatrixXd jacobian_kdl(const Robot& robot, const Eigen::VectorXd& q) {
  KDL::ChainJntToJacSolver solver(robot.chain());
  KDL::Jacobian J(robot.n());
  solver.JntToJac(to_jnt(q), J);
  return J.data;
}

Eigen::MatrixXd mass_matrix(const Robot& robot, const Eigen::VectorXd& q) {
  require(robot.has_dynamics(), "robot '" + robot.name() + "': the file gives no link masses or "
                                "inertias (kinematics only): no mass matrix");
  KDL::ChainDynParam dyn(robot.chain(), KDL::Vector::Zero());
  KDL::JntSpaceInertiaMatrix M(robot.n());
  dyn.JntToMass(to_jnt(q), M);
  return M.data;
}

}  // namespace freeswing
