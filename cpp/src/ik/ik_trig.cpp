// Small exact equations shared by the closed forms: a trigonometric equation of degree 1
// (IK-Geo subproblems 3 and 4), one of degree 2 (a quartic in the tangent half-angle), and a
// line meeting a circle in the plane. Each returns every real root: none can be missed.
#include <cmath>

#include "ik/ik_internal.hpp"

namespace freeswing::ik {

int trig1_roots(double e0, double e1, double e2, double eps, double* u) {
  const double rho = std::hypot(e1, e2);
  if (rho <= eps) return std::abs(e0) <= eps ? -1 : 0;
  double c = -e0 / rho;
  if (std::abs(c) > 1 + 1e-9) return 0;
  c = std::max(-1.0, std::min(1.0, c));
  const double phi = std::atan2(e2, e1), h = std::acos(c);
  u[0] = phi - h;
  if (h < 1e-12) return 1;
  u[1] = phi + h;
  return 2;
}

namespace {
// cos, sin of the sample angles jπ/4
constexpr double kC[8] = {1, M_SQRT1_2, 0, -M_SQRT1_2, -1, -M_SQRT1_2, 0, M_SQRT1_2};
constexpr double kS[8] = {0, M_SQRT1_2, 1, M_SQRT1_2, 0, -M_SQRT1_2, -1, -M_SQRT1_2};
}  // namespace

int trig2_roots(const double* Fs, double eps, double* y) {
  int jmax = 0;
  for (int j = 1; j < 8; ++j)
    if (std::abs(Fs[j]) > std::abs(Fs[jmax])) jmax = j;
  if (std::abs(Fs[jmax]) <= eps) return -1;
  double a0 = 0, a1 = 0, b1 = 0, a2 = 0, b2 = 0;
  for (int j = 0; j < 8; ++j) {
    a0 += Fs[j];
    a1 += Fs[j] * kC[j];
    b1 += Fs[j] * kS[j];
    a2 += Fs[j] * kC[(2 * j) % 8];
    b2 += Fs[j] * kS[(2 * j) % 8];
  }
  a0 /= 8;
  a1 /= 4;
  b1 /= 4;
  a2 /= 4;
  b2 /= 4;
  // y = φ + 2·atan(t), with φ + π at the largest sample: the quartic's leading coefficient
  // F(φ + π) is then as far from 0 as it gets (no root escapes to t = ∞).
  const double phi = jmax * (M_PI / 4) - M_PI;
  const int jp = (jmax + 4) % 8;  // φ = jp·π/4 (mod 2π)
  const double c1p = kC[jp], s1p = kS[jp], c2p = kC[(2 * jp) % 8], s2p = kS[(2 * jp) % 8];
  const double A1c = a1 * c1p + b1 * s1p, B1c = b1 * c1p - a1 * s1p;
  const double A2c = a2 * c2p + b2 * s2p, B2c = b2 * c2p - a2 * s2p;
  const double poly[5] = {a0 + A1c + A2c, 2 * B1c + 4 * B2c, 2 * a0 - 6 * A2c, 2 * B1c - 4 * B2c,
                          a0 - A1c + A2c};
  double roots[4];
  const int nr = poly_real_roots(poly, 4, roots);
  for (int r = 0; r < nr; ++r) y[r] = phi + 2 * std::atan(roots[r]);
  return nr;
}

int line_circle(const Eigen::Vector2d& c, double g, double r, Eigen::Vector2d* z) {
  const double c2 = c.squaredNorm();
  if (!(c2 > 1e-24)) return -1;
  const Eigen::Vector2d z0 = (g / c2) * c;
  const double h2 = r * r - g * g / c2;
  if (h2 < -1e-9 * (r * r + 1e-30)) return 0;
  const double h = std::sqrt(std::max(0.0, h2));
  const Eigen::Vector2d t = Eigen::Vector2d(-c.y(), c.x()) / std::sqrt(c2);
  z[0] = z0 - h * t;
  if (h <= 1e-12 * (r + 1e-30)) return 1;
  z[1] = z0 + h * t;
  return 2;
}

}  // namespace freeswing::ik
