// Closed-form subproblem for a chain Rz(x)·A1·[group of k parallel joints]·B·Rz(y)·C·Rz(w) = Q.
//
// The group's product Rz(g1)·G2·Rz(g2)(·G3·Rz(g3)) keeps its axis z (up to the sign σ) and
// shifts along it by a constant c0, whatever g. That gives three equations in (x, y, w) only:
//   (E1) the group axis z_g = Rz(x)·a makes a fixed angle with joint x's axis: e_z·z_g = a_z;
//   (E2) the end of the group lies at axial height c1 = c0 + a·A1.p along z_g;
//   and z_g's direction, which fixes x once y, w are known.
// Written from the tip side, z_g = σ·Q.R·Rz(−w)·v(y) with v(y) = Cᵀ·Rz(−y)·Bᵀe_z, (E1), (E2)
// become  g·ω = γ1(y),  h·ω = γ2(y)  for ω = R2(−w)·v_xy(y), where g = (Qᵀe_z)_xy, h = (QᵀQ.p)_xy,
// so ω = K⁻¹γ(y) and |ω|² = |v_xy(y)|² is a trigonometric polynomial of degree 2 in y: a quartic
// in tan(y/2), ≤ 4 roots. Each root gives w (the angle from v_xy to ω) and x; the group is then a
// planar 3R (two elbows) or, for k = 2, a planar 2R that reaches only one circle (residual).
#include <algorithm>
#include <cmath>

#include "ik/ik_internal.hpp"

namespace freeswing::ik {

Split make_split(int k, const Frame& A1, const Frame& G2, const Frame& G3, const Frame& B,
                 const Frame& C) {
  Split s;
  s.k = k;
  s.A1 = A1;
  s.A1inv = inv(A1);
  s.G2 = G2;
  s.G3 = G3;
  s.B = B;
  s.Binv = inv(B);
  const double sig2 = G2.R(2, 2) > 0 ? 1.0 : -1.0;
  const double sig3 = k == 3 ? (G3.R(2, 2) > 0 ? 1.0 : -1.0) : 1.0;
  s.sigma = sig2 * sig3;
  s.sig2 = sig2;
  s.sig3 = sig3;
  s.ca2 = G2.R(0, 0);
  s.sa2 = G2.R(1, 0);
  s.a2 = std::atan2(s.sa2, s.ca2);
  if (k == 3) {
    s.ca3 = G3.R(0, 0);
    s.sa3 = G3.R(1, 0);
    s.a3 = std::atan2(s.sa3, s.ca3);
  }
  s.binv_x = s.Binv.R.col(0);
  const double c0 = G2.p.z() + (k == 3 ? sig2 * G3.p.z() : 0.0);
  s.a = A1.R.col(2);
  s.c1 = c0 + s.a.dot(A1.p);
  s.bw = B.R.row(2).transpose();
  const Eigen::Vector3d bp = -(B.R.transpose() * B.p);
  s.bwbp = s.bw.dot(bp);
  s.Cinv = inv(C);
  s.cinv = s.Cinv.p;
  s.CRt = C.R.transpose();
  s.p2 = G2.p.head<2>();
  s.M2 = G2.R.topLeftCorner<2, 2>();
  s.p3 = k == 3 ? Eigen::Vector2d(G3.p.head<2>()) : Eigen::Vector2d::Zero();
  s.p2n2 = s.p2.squaredNorm();
  s.p3n2 = s.p3.squaredNorm();
  const Eigen::Vector2d d = s.M2.transpose() * s.p2;
  s.al = d.dot(s.p3);
  s.be = s.p3.x() * d.y() - s.p3.y() * d.x();
  s.rho = std::hypot(s.al, s.be);
  s.base = std::atan2(s.be, s.al);
  // Joint x must not be parallel to the group, joint y not either (else v is constant).
  const double axy = std::hypot(s.a.x(), s.a.y());
  const double bxy = std::hypot(s.bw.x(), s.bw.y());
  s.ok = axy > 1e-9 && bxy > 1e-9 && (k == 3 || s.p2n2 > 1e-18);
  return s;
}

namespace {

struct Eval {
  Eigen::Vector3d v;
  double n1, n2, F;
};

// cos, sin of the sample angles jπ/4
constexpr double kC[8] = {1, M_SQRT1_2, 0, -M_SQRT1_2, -1, -M_SQRT1_2, 0, M_SQRT1_2};
constexpr double kS[8] = {0, M_SQRT1_2, 1, M_SQRT1_2, 0, -M_SQRT1_2, -1, -M_SQRT1_2};

inline Eval eval_cs(const Split& s, const Eigen::Vector3d& g, const Eigen::Vector3d& h,
                    double det, double cy, double sy) {
  Eval e;
  e.v.noalias() = s.CRt * rz_t(cy, sy, s.bw);
  const double g1 = s.sigma * s.a.z() - g.z() * e.v.z();
  const double g2 = s.sigma * s.c1 - e.v.dot(s.cinv) - s.bwbp - h.z() * e.v.z();
  e.n1 = h.y() * g1 - g.y() * g2;
  e.n2 = -h.x() * g1 + g.x() * g2;
  e.F = e.n1 * e.n1 + e.n2 * e.n2 - det * det * (e.v.x() * e.v.x() + e.v.y() * e.v.y());
  return e;
}

inline Eval eval(const Split& s, const Eigen::Vector3d& g, const Eigen::Vector3d& h, double det,
                 double y) {
  return eval_cs(s, g, h, det, std::cos(y), std::sin(y));
}

}  // namespace

int split_solve(const Split& s, const Frame& Q, double (*out)[6], double* res, double (*cs)[12]) {
  const Eigen::Vector3d g = Q.R.row(2).transpose();
  const Eigen::Vector3d h = Q.R.transpose() * Q.p;
  const double det = g.x() * h.y() - g.y() * h.x();
  const double hscale = 1.0 + h.norm() + std::abs(s.c1) + s.cinv.norm();
  if (std::abs(det) < 1e-9 * hscale) return -1;  // tip axis meets joint x's axis: degenerate

  // F(y) is a trigonometric polynomial of degree 2: 8 samples give its coefficients exactly.
  double Fs[8], scale = 0;
  for (int j = 0; j < 8; ++j) {
    const Eval e = eval_cs(s, g, h, det, kC[j], kS[j]);
    Fs[j] = e.F;
    scale += e.n1 * e.n1 + e.n2 * e.n2 + det * det * e.v.squaredNorm();
  }
  double ys[4];
  const int nr = trig2_roots(Fs, 1e-13 * scale, ys);
  if (nr < 0) return -1;  // F ≡ 0: a continuum of solutions
  int nc = 0;
  // Angles are formed once each by atan2 from the vectors they turn; their cosines and sines
  // are read off the same vectors (no atan2 of a difference, no sincos of a result).
  for (int r = 0; r < nr; ++r) {
    const double y = ys[r];
    const double cy = std::cos(y), sy = std::sin(y);
    const Eval e = eval_cs(s, g, h, det, cy, sy);
    const double wx = e.n1 / det, wy = e.n2 / det;  // ω = Rz(−w)·v_xy
    const double wd = wx * e.v.x() + wy * e.v.y(), wc = wx * e.v.y() - wy * e.v.x();
    const double wn = std::sqrt(wd * wd + wc * wc);
    const double w = wn > 0 ? std::atan2(wc, wd) : std::atan2(e.v.y(), e.v.x()) - std::atan2(wy, wx);
    const double cw = wn > 0 ? wd / wn : std::cos(w), sw = wn > 0 ? wc / wn : std::sin(w);
    const Eigen::Vector3d zg = s.sigma * (Q.R * rz_t(cw, sw, e.v));  // Rz(−w)·v
    const double xd = zg.x() * s.a.x() + zg.y() * s.a.y(), xc = s.a.x() * zg.y() - s.a.y() * zg.x();
    const double xn = std::sqrt(xd * xd + xc * xc);
    const double x = xn > 0 ? std::atan2(xc, xd) : -std::atan2(s.a.y(), s.a.x());
    const double cx = xn > 0 ? xd / xn : std::cos(x), sx = xn > 0 ? xc / xn : std::sin(x);
    // G = A1⁻¹·Rz(−x)·Q·Rz(−w)·C⁻¹·Rz(−y)·B⁻¹: only its position and its rotation's first
    // column (G.R·e_x) are needed, as vectors pulled through the product
    Eigen::Vector3d gx = rz_t(cy, sy, s.binv_x), gp = rz_t(cy, sy, s.Binv.p);
    gx = s.Cinv.R * gx;
    gp = s.Cinv.R * gp + s.Cinv.p;
    gx = Q.R * rz_t(cw, sw, gx);
    gp = Q.R * rz_t(cw, sw, gp) + Q.p;
    gx = s.A1inv.R * rz_t(cx, sx, gx);
    gp = s.A1inv.R * rz_t(cx, sx, gp) + s.A1inv.p;
    const Eigen::Vector2d P = gp.head<2>();
    if (s.k == 2) {
      const double g1 = std::atan2(P.y(), P.x()) - std::atan2(s.p2.y(), s.p2.x());
      const Eigen::Vector3d X0 = (rz(g1).R * s.G2.R).transpose() * gx;  // X·e_x
      double* o = out[nc];
      o[0] = x;
      o[1] = g1;
      o[2] = std::atan2(X0.y(), X0.x());
      o[3] = y;
      o[4] = w;
      res[nc] = P.norm() - std::sqrt(s.p2n2);
      ++nc;
      continue;
    }
    // the group's rotation angle ψ: G.R = Rz(ψ)·F2·F3 at a solution (G.R·e_x = (cos ψ, sin ψ, 0))
    const double psi = std::atan2(gx.y(), gx.x());
    const double pn = std::hypot(gx.x(), gx.y());
    const double cpsi = pn > 0 ? gx.x() / pn : 1, spsi = pn > 0 ? gx.y() / pn : 0;
    const double rho = s.rho;
    double kap = 0.5 * (P.squaredNorm() - s.p2n2 - s.p3n2);
    if (!(rho > 0) || std::abs(kap) > rho * (1 + 1e-9)) continue;  // out of the planar reach
    kap = std::max(-rho, std::min(rho, kap));
    const double ch = kap / rho, sh = std::sqrt(std::max(0.0, 1 - ch * ch));  // half = acos(ch)
    const double half = std::atan2(sh, ch);
    const double cb = s.al / rho, sb = s.be / rho;
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      if (sgn == 1 && half == 0) break;
      const double g2 = s.base + sgn * half;
      const double c2 = cb * ch - sgn * sb * sh, s2 = sb * ch + sgn * cb * sh;  // of g2
      const Eigen::Vector2d rr = s.p2 + s.M2 * Eigen::Vector2d(c2 * s.p3.x() - s2 * s.p3.y(),
                                                               s2 * s.p3.x() + c2 * s.p3.y());
      // g1 turns rr onto P
      const double gd = rr.dot(P), gc = rr.x() * P.y() - rr.y() * P.x();
      const double gn = std::sqrt(gd * gd + gc * gc);
      const double g1 = std::atan2(gc, gd);
      const double c1 = gn > 0 ? gd / gn : std::cos(g1), s1 = gn > 0 ? gc / gn : std::sin(g1);
      // g3 = σ3·(σ2·(ψ − g1 − a2) − g2 − a3), and its cosine and sine by the same sums
      double* o = out[nc];
      o[0] = x;
      o[1] = g1;
      o[2] = g2;
      o[3] = wrap_pi(s.sig3 * (s.sig2 * (psi - g1 - s.a2) - g2 - s.a3));
      o[4] = y;
      o[5] = w;
      if (cs) {
        // e^{i(ψ − g1 − a2)}, then the power σ2, times e^{−i(g2 + a3)}, then the power σ3
        const double c12 = c1 * s.ca2 - s1 * s.sa2, s12 = s1 * s.ca2 + c1 * s.sa2;  // g1 + a2
        double cA = cpsi * c12 + spsi * s12, sA = spsi * c12 - cpsi * s12;
        sA *= s.sig2;
        const double c23 = c2 * s.ca3 - s2 * s.sa3, s23 = s2 * s.ca3 + c2 * s.sa3;  // g2 + a3
        const double c3 = cA * c23 + sA * s23;
        const double s3 = s.sig3 * (sA * c23 - cA * s23);
        const double v[12] = {cx, sx, c1, s1, c2, s2, c3, s3, cy, sy, cw, sw};
        std::copy(v, v + 12, cs[nc]);
      }
      ++nc;
    }
  }
  return nc;
}

}  // namespace freeswing::ik
