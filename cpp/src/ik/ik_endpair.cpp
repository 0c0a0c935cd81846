// End-pair sweep: a 6-chain whose first two axes meet at a point S (Panda and xArm7 with J1, J2
// or J3 locked: the shoulder). S is fixed in the base and in frame 1, so with t = T⁻¹·S
// (S seen from the tip) and B the chain after joint 1:
//   B·t = A2·Rz(u2)·A3·Rz(u3)·A4·Rz(u4)·[A5·Rz(u5)·A6·t] = s1.
// For each sample of u5 the bracket is a fixed point and u2..u4 solve a 3R positioning problem
// (as in the spherical-wrist closed form: a quartic, or two degree-1 equations when axes 3 and 4
// meet or are parallel). Then N = A0ᵀ·T·Bᵀ must be Rz(u0)·A1·Rz(u1): its third column has the
// fixed height A1(2,2), which leaves one residual per branch, r = N(2,2) − A1(2,2); u0 and u1
// follow (subproblem 1). The roots of r are bracketed and polished like the parallel-pair sweep.
#include <cmath>

#include "ik/ik_internal.hpp"

namespace freeswing::ik {

namespace {

constexpr double kGeomTol = 1e-5;  // as the spherical wrist: URDFs round π/2 to 1.5708

inline Eigen::Matrix3d rzm(double t) {
  const double c = std::cos(t), s = std::sin(t);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

// Solutions (u2, u3, u4) of A2·Rz(u2)·A3·Rz(u3)·A4·Rz(u4)·p = W given y = A2⁻¹·W; ≤ 4, or −1
// when a parameter is left free (then the sample is skipped: a continuum).
int position3r(const EndPairPlan& P, const Eigen::Vector3d& y, const Eigen::Vector3d& p,
               double (*out)[3]) {
  const Frame* A = P.A;  // A[3], A[4] play A1, A2 of the spherical-wrist derivation
  const double yy = y.squaredNorm(), a1p2 = A[3].p.squaredNorm();
  struct G {
    Eigen::Vector3d m;
    double g1, g2;
  };
  auto eval = [&](double cu, double su) {
    G e;
    const Eigen::Vector3d r(cu * p.x() - su * p.y(), su * p.x() + cu * p.y(), p.z());
    e.m.noalias() = A[4].R * r;
    e.m += A[4].p;
    e.g1 = 0.5 * (yy - a1p2 - e.m.squaredNorm()) - P.b.z() * e.m.z();
    e.g2 = y.z() - A[3].p.z() - P.a.z() * e.m.z();
    return e;
  };
  double us[4];
  const int nu = position_angle_roots(P, eval, 1e-10 * P.scale * P.scale, us);
  if (nu < 0) return -1;
  const double tol = 1e-9 * P.scale;
  int n = 0;
  for (int k = 0; k < nu && n < 4; ++k) {
    const G e = eval(std::cos(us[k]), std::sin(us[k]));
    const double r = e.m.head<2>().norm();
    Eigen::Vector2d z[2];
    const int nz = position_xy(P, e, r, z);
    if (nz < 0 || (nz > 0 && r < tol)) return -1;
    for (int i = 0; i < nz && n < 4; ++i) {
      const double u3 = std::atan2(z[i].y(), z[i].x()) - std::atan2(e.m.y(), e.m.x());
      const Eigen::Vector3d X = A[3].R * (rzm(u3) * e.m) + A[3].p;
      if (X.head<2>().norm() < tol) return -1;
      out[n][0] = std::atan2(y.y(), y.x()) - std::atan2(X.y(), X.x());
      out[n][1] = u3;
      out[n][2] = us[k];
      ++n;
    }
  }
  return n;
}

}  // namespace

bool make_endpair(const ReducedChain& c, EndPairPlan& p) {
  if (!begin_plan(c, p)) return false;
  const double L = chain_scale(c);
  // axes 0 and 1 meet: axis 1 (through A1.p along A1.R·e_z) crosses the z axis of frame 0
  double s0, miss;
  if (!meet_next(c.A[1], kGeomTol * L, s0, miss)) return false;
  const Eigen::Vector3d S0(0, 0, s0);
  p.S = c.A[0].R * S0 + c.A[0].p;
  const Frame A1i = inv(c.A[1]);
  p.s1 = A1i.R * S0 + A1i.p;
  p.cos01 = c.A[1].R(2, 2);
  p.a = c.A[3].R.row(2).transpose();
  p.b = c.A[3].R.transpose() * c.A[3].p;
  p.det = p.b.x() * p.a.y() - p.b.y() * p.a.x();
  p.scale = L;
  const double axy = p.a.head<2>().norm();
  if (std::abs(p.det) > kGeomTol * L) {
    p.kcase = 0;
  } else if (axy < kGeomTol) {
    p.kcase = 1;
    if (p.b.head<2>().norm() < kGeomTol * L) return false;
  } else {
    p.kcase = 2;
    p.lambda = p.b.head<2>().dot(p.a.head<2>()) / (axy * axy);
  }
  p.ok = true;
  return true;
}

void endpair_solve(const EndPairPlan& P, const ReducedChain& c, const Frame& target, int samples,
                   double tol, std::vector<Vec6>& raw, SweepScratch& sc) {
  const Frame* A = P.A;
  const int N = std::max(8, samples);
  constexpr int kStride = 7;
  sc.cand.resize(static_cast<size_t>(N) * 4 * kStride);
  sc.count.assign(N, 0);
  const Eigen::Vector3d t = target.R.transpose() * (P.S - target.p);  // S seen from the tip
  const Eigen::Vector3d t6 = A[6].R * t + A[6].p;
  const Eigen::Vector3d y = A[2].R.transpose() * (P.s1 - A[2].p);
  const Eigen::Matrix3d M0 = A[0].R.transpose() * target.R;
  const Eigen::Vector3d a1 = A[1].R.col(2);
  const double th1 = std::atan2(a1.y(), a1.x());
  double sol[4][3];
  for (int j = 0; j < N; ++j) {
    const double s = -M_PI + 2 * M_PI * j / N;
    const double cs = std::cos(s), sn = std::sin(s);
    const Eigen::Vector3d r(cs * t6.x() - sn * t6.y(), sn * t6.x() + cs * t6.y(), t6.z());
    const Eigen::Vector3d p3 = A[5].R * r + A[5].p;
    const int ns = position3r(P, y, p3, sol);
    double* dst = &sc.cand[static_cast<size_t>(j) * 4 * kStride];
    int k = 0;
    for (int i = 0; i < ns; ++i) {
      // N = A0ᵀ·T·Bᵀ (rotations): B = A2·Rz(u2)·A3·Rz(u3)·A4·Rz(u4)·A5·Rz(u5)·A6
      const Eigen::Matrix3d BR = A[2].R * rzm(sol[i][0]) * A[3].R * rzm(sol[i][1]) * A[4].R *
                                 rzm(sol[i][2]) * A[5].R * rzm(s) * A[6].R;
      const Eigen::Matrix3d Nm = M0 * BR.transpose();
      const Eigen::Vector3d nz = Nm.col(2);
      const double u0 = std::atan2(nz.y(), nz.x()) - th1;
      const Eigen::Matrix3d X = (rzm(u0) * A[1].R).transpose() * Nm;
      double* o = dst + k * kStride;
      o[0] = u0;
      o[1] = std::atan2(X(1, 0), X(0, 0));
      o[2] = sol[i][0];
      o[3] = sol[i][1];
      o[4] = sol[i][2];
      o[5] = s;
      o[6] = nz.z() - P.cos01;
      ++k;
    }
    sc.count[j] = k;
  }
  sweep_branches(c, target, N, tol, raw, sc);
}

}  // namespace freeswing::ik
