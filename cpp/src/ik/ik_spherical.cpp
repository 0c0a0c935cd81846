// Closed form for a 6-chain whose last three axes meet at one point W (a spherical wrist; a
// spherical shoulder is the same problem on the inverted chain). Pieper's decoupling, written
// with the subproblems of IK-Geo (Elias & Wen 2022):
//
//   position: A0·Rz(u0)·A1·Rz(u1)·m(u2) = W, m(u2) = A2·Rz(u2)·p3. In frame 1, with
//   a = A1ᵀe_z (axis 0) and b = A1.Rᵀ·A1.p, the distance |X| = |y| and the height X_z = y_z are
//   two equations linear in z = (Rz(u1)·m)_xy:  b_xy·z = g1(u2),  a_xy·z = g2(u2),  where g1, g2
//   are trigonometric polynomials of degree 1 in u2. If K = [b_xy; a_xy] is regular, z = K⁻¹g and
//   |z|² = |m_xy|² is of degree 2 in u2 (a quartic). If K is singular (axes 0 and 1 meet or are
//   parallel) a combination of the two equations is free of u1: one degree-1 equation in u2
//   (subproblem 3/4), then z on a line and a circle. u0 follows from the direction of X.
//   orientation: Rz(u3)·A4·Rz(u4)·A5·Rz(u5) = M: the third axis must reach M·e_z — one degree-1
//   equation in u4 (subproblem 4), then u3 and u5 (subproblem 1).
//
// Every step returns all its real roots, so the candidates contain every solution. A parameter
// that no equation fixes (all three of joints 0–2 through one point, W on axis 0 or 1, or a wrist
// at its singularity) is a self-motion continuum: it is sampled and reported as such.
#include <algorithm>
#include <cmath>

#include "ik/ik_internal.hpp"

namespace freeswing::ik {

namespace {

constexpr double kGeomTol = 1e-5;

inline Eigen::Matrix3d rzcs(double c, double s) {
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
inline Eigen::Matrix3d rzm(double t) { return rzcs(std::cos(t), std::sin(t)); }

// The cosine and sine of t = atan2(a) − atan2(b), read off the two vectors (no sincos); from t
// itself if either vanishes.
inline void diff_cs(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double t, double* cs) {
  const double n = a.norm() * b.norm();
  if (n > 1e-300) {
    cs[0] = a.dot(b) / n;
    cs[1] = (a.y() * b.x() - a.x() * b.y()) / n;
  } else {
    cs[0] = std::cos(t);
    cs[1] = std::sin(t);
  }
}


}  // namespace

bool make_spherical(const ReducedChain& c, SphericalPlan& p) {
  if (!begin_plan(c, p)) return false;
  const double L = chain_scale(c);
  // Axes that meet within 1e-5·L (URDFs round π/2 to 1.5708: 4e-6 rad) are taken to meet: the
  // closed form then seeds Newton on the true chain, which moves each solution by O(1e-5).
  const double tol = kGeomTol * L;
  double s, miss;
  if (!meet_next(c.A[4], tol, s, miss)) return false;
  const Eigen::Vector3d W3(0, 0, s);
  const Eigen::Vector3d W4 = inv(c.A[4]).R * W3 + inv(c.A[4]).p;
  if (W4.head<2>().norm() > tol) return false;
  const Frame A5i = inv(c.A[5]);
  const Eigen::Vector3d W5 = A5i.R * W4 + A5i.p;
  if (W5.head<2>().norm() > tol) return false;  // axis 5 misses W
  double dev = std::max({miss, W4.head<2>().norm(), W5.head<2>().norm()});
  const Frame A6i = inv(c.A[6]);
  p.w_tip = A6i.R * W5 + A6i.p;
  p.p3 = c.A[3].R * W3 + c.A[3].p;
  p.a = c.A[1].R.row(2).transpose();
  p.b = c.A[1].R.transpose() * c.A[1].p;
  p.det = p.b.x() * p.a.y() - p.b.y() * p.a.x();
  p.scale = L + p.p3.norm();
  const double axy = p.a.head<2>().norm();
  if (std::abs(p.det) > kGeomTol * p.scale) {
    p.kcase = 0;
  } else if (axy < kGeomTol) {
    p.kcase = 1;
    dev = std::max(dev, axy * L);
    if (p.b.head<2>().norm() < tol) return false;  // axes 0 and 1 coincide
  } else {
    p.kcase = 2;
    dev = std::max(dev, std::abs(p.det));
    p.lambda = p.b.head<2>().dot(p.a.head<2>()) / (axy * axy);
  }
  // Exact (to rounding) geometry: the closed form is complete. Snapped geometry: Newton moves
  // each candidate to the true chain, but a near-tangent pair can be lost, so not proven.
  p.exact = dev <= 1e-9 * L;
  p.ok = true;
  return true;
}

void spherical_solve(const SphericalPlan& p, const Frame& target, int samples,
                     std::vector<Vec6>& out, SphericalStatus& st, std::vector<Cs6>* cs_out) {
  const Frame* A = p.A;
  const Eigen::Vector3d W = target.R * p.w_tip + target.p;
  const Eigen::Vector3d y = A[0].R.transpose() * (W - A[0].p);
  const double yy = y.squaredNorm(), a1p2 = A[1].p.squaredNorm();
  const double L2 = p.scale * p.scale;
  const double tol = 1e-9 * p.scale;

  struct G {
    Eigen::Vector3d m;
    double g1, g2;
  };
  auto eval = [&](double cu, double su) {
    G e;
    const Eigen::Vector3d r(cu * p.p3.x() - su * p.p3.y(), su * p.p3.x() + cu * p.p3.y(), p.p3.z());
    e.m.noalias() = A[2].R * r;
    e.m += A[2].p;
    e.g1 = 0.5 * (yy - a1p2 - e.m.squaredNorm()) - p.b.z() * e.m.z();
    e.g2 = y.z() - A[1].p.z() - p.a.z() * e.m.z();
    return e;
  };
  auto sample = [&](int k) { return -M_PI + 2 * M_PI * k / samples; };

  // Orientation of the wrist once u0..u2 are known.
  const Eigen::Matrix3d Mt = target.R * A[6].R.transpose();
  const Eigen::Vector3d cw = A[5].R.col(2), aw = A[4].R.row(2).transpose();
  // u: u0..u2, c: their cosines and sines [c0, s0, c1, s1, c2, s2].
  auto wrist = [&](const double* u, const double* c) {
    const Eigen::Matrix3d F3 = A[0].R * rzcs(c[0], c[1]) * A[1].R * rzcs(c[2], c[3]) * A[2].R *
                               rzcs(c[4], c[5]) * A[3].R;
    const Eigen::Matrix3d M = F3.transpose() * Mt;
    const Eigen::Vector3d d = M.col(2);
    const double e1 = aw.x() * cw.x() + aw.y() * cw.y(), e2 = aw.y() * cw.x() - aw.x() * cw.y();
    double u4s[2];
    const int n4 = trig1_roots(aw.z() * cw.z() - d.z(), e1, e2, 1e-12, u4s);
    if (n4 < 0) { st.degenerate = true; return; }
    for (int k = 0; k < n4; ++k) {
      const double c4 = std::cos(u4s[k]), s4 = std::sin(u4s[k]);
      const Eigen::Matrix3d R4 = A[4].R * rzcs(c4, s4);
      const Eigen::Vector3d v = R4 * cw;
      auto finish = [&](double u3, double c3, double s3) {
        const Eigen::Matrix3d X = (rzcs(c3, s3) * R4 * A[5].R).transpose() * M;
        out.push_back({u[0], u[1], u[2], u3, u4s[k], std::atan2(X(1, 0), X(0, 0))});
        if (!cs_out) return;
        const double h = std::hypot(X(0, 0), X(1, 0));
        cs_out->push_back({c[0], c[1], c[2], c[3], c[4], c[5], c3, s3, c4, s4,
                           h > 0 ? X(0, 0) / h : 1.0, h > 0 ? X(1, 0) / h : 0.0});
      };
      if (v.head<2>().norm() < 1e-9) {  // axis 5 on axis 3: only u3 + u5 is fixed
        st.continuum = true;
        for (int j = 0; j < samples; ++j) finish(sample(j), std::cos(sample(j)), std::sin(sample(j)));
      } else {
        const double u3 = std::atan2(d.y(), d.x()) - std::atan2(v.y(), v.x());
        double c3[2];
        diff_cs(d.head<2>(), v.head<2>(), u3, c3);
        finish(u3, c3[0], c3[1]);
      }
    }
  };

  // Joints 0 and 1 from u2 and z = (Rz(u1)·m)_xy.
  auto shoulder = [&](double u2, double c2, double s2, const Eigen::Vector2d& z,
                      const Eigen::Vector3d& m) {
    double u[6] = {0, 0, u2, 0, 0, 0};
    double c[6] = {1, 0, 1, 0, c2, s2};
    auto with_u1 = [&](double u1, double c1, double s1) {
      u[1] = u1;
      c[2] = c1;
      c[3] = s1;
      const Eigen::Vector3d X = A[1].R * (rzcs(c1, s1) * m) + A[1].p;
      if (X.head<2>().norm() < tol && y.head<2>().norm() < tol) {  // W on axis 0
        st.continuum = true;
        for (int j = 0; j < samples; ++j) {
          u[0] = sample(j);
          c[0] = std::cos(u[0]);
          c[1] = std::sin(u[0]);
          wrist(u, c);
        }
        return;
      }
      u[0] = std::atan2(y.y(), y.x()) - std::atan2(X.y(), X.x());
      diff_cs(y.head<2>(), X.head<2>(), u[0], c);
      wrist(u, c);
    };
    if (m.head<2>().norm() < tol) {  // W on axis 1
      st.continuum = true;
      for (int j = 0; j < samples; ++j) with_u1(sample(j), std::cos(sample(j)), std::sin(sample(j)));
      return;
    }
    const double u1 = std::atan2(z.y(), z.x()) - std::atan2(m.y(), m.x());
    double c1[2];
    diff_cs(z, m.head<2>(), u1, c1);
    with_u1(u1, c1[0], c1[1]);
  };

  auto solve_u2 = [&](double u2) {
    const double c2 = std::cos(u2), s2 = std::sin(u2);
    const G e = eval(c2, s2);
    const double r = e.m.head<2>().norm();
    Eigen::Vector2d z[2];
    const int nz = position_xy(p, e, r, z);
    for (int k = 0; k < nz; ++k) shoulder(u2, c2, s2, z[k], e.m);
  };

  double u2s[4];
  const int n2 = position_angle_roots(p, eval, 1e-10 * L2, u2s);
  if (n2 < 0) {  // no equation fixes u2: a continuum (or, for the quartic, a degenerate pose)
    st.continuum = true;
    for (int j = 0; j < samples; ++j) solve_u2(sample(j));
    return;
  }
  for (int k = 0; k < n2; ++k) solve_u2(u2s[k]);
}

}  // namespace freeswing::ik
