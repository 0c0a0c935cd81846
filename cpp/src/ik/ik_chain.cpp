// The reduced chain (locked joint fused away), its kinematics, and Newton polishing on it.
#include <cmath>

#include "freeswing/core/error.hpp"
#include "ik/ik_internal.hpp"

namespace freeswing {

using ik::mul;
using ik::mul_rz;

namespace {
Frame to_frame(const Eigen::Isometry3d& T) {
  Frame F;
  F.R = T.linear();
  F.p = T.translation();
  return F;
}
}  // namespace

ReducedChain reduce_chain(const Robot& robot, int locked, double angle) {
  require(locked >= -1 && locked < robot.n(), "locked: joint index out of range");
  ReducedChain c;
  c.n = robot.n();
  c.locked = locked;
  c.locked_angle = locked >= 0 ? angle : 0.0;
  c.A[0] = to_frame(robot.base());
  int m = 0;
  for (int j = 0; j < robot.n(); ++j) {
    if (j == locked) {
      mul_rz(c.A[m], angle);
      c.A[m] = mul(c.A[m], to_frame(robot.after(j)));
    } else {
      c.joint[m] = j;
      c.lower[m] = robot.joints()[j].lower;
      c.upper[m] = robot.joints()[j].upper;
      ++m;
      c.A[m] = to_frame(robot.after(j));
    }
  }
  c.m = m;
  return c;
}

Frame chain_fk(const ReducedChain& c, const double* u) {
  Frame F = c.A[0];
  for (int i = 0; i < c.m; ++i) {
    mul_rz(F, u[i]);
    F.p.noalias() += F.R * c.A[i + 1].p;
    F.R = F.R * c.A[i + 1].R;
  }
  return F;
}

namespace ik {
Frame chain_fk_cs(const ReducedChain& c, const double* cs) {
  Frame F = c.A[0];
  for (int i = 0; i < c.m; ++i) {
    mul_rz_cs(F, cs[2 * i], cs[2 * i + 1]);
    F.p.noalias() += F.R * c.A[i + 1].p;
    F.R = F.R * c.A[i + 1].R;
  }
  return F;
}
}  // namespace ik

void chain_jacobian(const ReducedChain& c, const double* u, Eigen::Matrix<double, 6, 6>& J,
                    Frame& ee) {
  Eigen::Matrix<double, 3, 6> z, o;
  Frame F = c.A[0];
  for (int i = 0; i < 6; ++i) {
    z.col(i) = F.R.col(2);
    o.col(i) = F.p;
    mul_rz(F, u[i]);
    F.p.noalias() += F.R * c.A[i + 1].p;
    F.R = F.R * c.A[i + 1].R;
  }
  for (int i = 0; i < 6; ++i) {
    J.block<3, 1>(0, i) = z.col(i).cross(F.p - o.col(i));
    J.block<3, 1>(3, i) = z.col(i);
  }
  ee = F;
}

bool axes_parallel(const ReducedChain& c, int i, double tol) {
  // Axis i+1 is z of (frame i)·Rz(u_i)·A_{i+1}; parallel for every u_i iff A_{i+1} keeps z.
  return std::abs(std::abs(c.A[i + 1].R(2, 2)) - 1.0) < tol;
}

namespace ik {

Eigen::Matrix<double, 6, 1> pose_error(const Frame& target, const Frame& F) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.p - F.p;
  e.tail<3>() = rotation_error(target.R, F.R);
  return e;
}

bool newton_polish(const ReducedChain& c, const Frame& target, double* u, double tol,
                   int max_iter) {
  Frame F = chain_fk(c, u);
  Eigen::Matrix<double, 6, 1> e = pose_error(target, F);
  // Closed-form candidates are usually exact already: no Jacobian needed.
  if (e.head<3>().norm() <= 1e-2 * tol && e.tail<3>().norm() <= 1e-2 * tol) return true;
  Eigen::Matrix<double, 6, 6> J;
  chain_jacobian(c, u, J, F);
  double err = e.squaredNorm();
  double lambda = 1e-12;
  for (int it = 0; it < max_iter; ++it) {
    if (e.head<3>().norm() <= 1e-2 * tol && e.tail<3>().norm() <= 1e-2 * tol) return true;
    const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> g = J.transpose() * e;
    bool accepted = false;
    for (int tries = 0; tries < 8 && !accepted; ++tries) {
      Eigen::Matrix<double, 6, 6> H = JtJ;
      H.diagonal().array() += lambda * (1.0 + JtJ.diagonal().array());
      Eigen::Matrix<double, 6, 1> d = H.ldlt().solve(g);
      const double dmax = d.cwiseAbs().maxCoeff();
      if (!(dmax < 1e6)) { lambda *= 100; continue; }
      if (dmax > 0.7) d *= 0.7 / dmax;  // trust region in joint space
      double un[6];
      for (int i = 0; i < 6; ++i) un[i] = u[i] + d(i);
      Eigen::Matrix<double, 6, 6> Jn;
      Frame Fn;
      chain_jacobian(c, un, Jn, Fn);
      const Eigen::Matrix<double, 6, 1> en = pose_error(target, Fn);
      const double errn = en.squaredNorm();
      if (errn < err || errn < 1e-28) {
        for (int i = 0; i < 6; ++i) u[i] = un[i];
        J = Jn;
        e = en;
        err = errn;
        lambda = std::max(lambda * 0.1, 1e-14);
        accepted = true;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) break;
  }
  return e.head<3>().norm() <= tol && e.tail<3>().norm() <= tol;
}

}  // namespace ik
}  // namespace freeswing
