// Real roots of a small real polynomial by derivative isolation: the roots of p' split the real
// line into intervals on which p is monotone, each holding at most one root, found by a
// safeguarded Laguerre–Newton–bisection. Exact in the sense that no simple root is missed.
#include <algorithm>
#include <cmath>

#include "ik/ik_internal.hpp"

namespace freeswing::ik {

namespace {

inline double horner(const double* c, int d, double x) {
  double v = c[d];
  for (int i = d - 1; i >= 0; --i) v = v * x + c[i];
  return v;
}

double refine(const double* c, int d, double lo, double hi, double flo, double fhi) {
  // start at the secant point of the bracket (p is monotone on it)
  double x = lo - flo * (hi - lo) / (fhi - flo);
  if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
  for (int it = 0; it < 100; ++it) {
    // p, p', p'' and Horner's rounding bound 2d·ε·Σ|c_i||x|^i: once |p(x)| is below it, the
    // sign of p(x) is noise and no step can locate the root better.
    double v = c[d], dv = 0, ddv = 0, m = std::abs(c[d]);
    const double ax = std::abs(x);
    for (int i = d - 1; i >= 0; --i) {
      ddv = ddv * x + dv;
      dv = dv * x + v;
      v = v * x + c[i];
      m = m * ax + std::abs(c[i]);
    }
    ddv *= 2;
    if (std::abs(v) <= 2 * d * 2.3e-16 * m) return x;
    if ((v < 0) == (flo < 0)) lo = x; else hi = x;
    // Laguerre's step (cubic near a simple root, and long strides far from it, where Newton
    // on a quartic only shrinks the distance by 3/4); Newton, then bisection, if it leaves the
    // bracket.
    const double G = dv / v, H = G * G - ddv / v;
    const double disc = std::max(0.0, (d - 1) * (d * H - G * G));
    const double den = G + std::copysign(std::sqrt(disc), G);
    double xn = den != 0 ? x - d / den : 0.5 * (lo + hi);
    if (!(xn > lo && xn < hi)) xn = dv != 0 ? x - v / dv : 0.5 * (lo + hi);
    if (!(xn > lo && xn < hi)) xn = 0.5 * (lo + hi);
    if (std::abs(xn - x) <= 1e-15 * (1 + std::abs(x)) || hi - lo <= 1e-15 * (1 + std::abs(x)))
      return xn;
    x = xn;
  }
  return x;
}

}  // namespace

int poly_real_roots(const double* c, int d, double* roots) {
  double cmax = 0;
  for (int i = 0; i <= d; ++i) cmax = std::max(cmax, std::abs(c[i]));
  while (d > 0 && std::abs(c[d]) <= 1e-15 * cmax) --d;
  if (d <= 0) return 0;
  if (d == 1) {
    roots[0] = -c[0] / c[1];
    return 1;
  }
  if (d == 2) {
    const double a = c[2], b = c[1], cc = c[0];
    const double disc = b * b - 4 * a * cc;
    if (disc < 0) {
      if (disc > -1e-12 * (b * b + std::abs(4 * a * cc))) {
        roots[0] = -b / (2 * a);
        return 1;
      }
      return 0;
    }
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    double r0 = q / a, r1 = q != 0 ? cc / q : r0;
    if (r0 > r1) std::swap(r0, r1);
    roots[0] = r0;
    roots[1] = r1;
    return 2;
  }
  double dc[8];
  for (int i = 0; i < d; ++i) dc[i] = (i + 1) * c[i + 1];
  double crit[8];
  const int nc = poly_real_roots(dc, d - 1, crit);
  // Fujiwara's bound on |root|: 2·max |c_i/c_d|^(1/(d−i)) (the last term halved). Within a
  // factor 2 of the largest root, so that the outer intervals are short and Newton from their
  // middle converges in a few steps (Cauchy's 1 + max |c_i/c_d| can be far larger).
  double bound = 0;
  for (int i = 0; i < d; ++i) {
    const double r = std::abs(c[i] / c[d]) * (i == 0 ? 0.5 : 1.0);
    const int k = d - i;
    bound = std::max(bound, k == 1   ? r
                           : k == 2 ? std::sqrt(r)
                           : k == 3 ? std::cbrt(r)
                           : k == 4 ? std::sqrt(std::sqrt(r))
                                    : std::pow(r, 1.0 / k));
  }
  bound = 2 * bound * (1 + 1e-12) + 1e-300;
  double pts[10];
  int np = 0;
  pts[np++] = -bound;
  for (int i = 0; i < nc; ++i)
    if (crit[i] > -bound && crit[i] < bound) pts[np++] = crit[i];
  pts[np++] = bound;
  double f[10], mag[10];
  for (int i = 0; i < np; ++i) {
    f[i] = horner(c, d, pts[i]);
    double m = 0, x = 1;
    for (int j = 0; j <= d; ++j, x *= std::abs(pts[i])) m += std::abs(c[j]) * x;
    mag[i] = m;
  }
  int nr = 0;
  for (int i = 0; i < np; ++i) {
    // A critical point where p (nearly) vanishes is a double root.
    const bool touch = i > 0 && i < np - 1 && std::abs(f[i]) <= 1e-12 * mag[i];
    if (touch) {
      if (nr == 0 || pts[i] - roots[nr - 1] > 1e-9 * (1 + std::abs(pts[i]))) roots[nr++] = pts[i];
      continue;
    }
    if (i + 1 < np && (f[i] < 0) != (f[i + 1] < 0) &&
        !(i + 1 < np - 1 && std::abs(f[i + 1]) <= 1e-12 * mag[i + 1])) {
      const double r = refine(c, d, pts[i], pts[i + 1], f[i], f[i + 1]);
      if (nr == 0 || r - roots[nr - 1] > 1e-9 * (1 + std::abs(r))) roots[nr++] = r;
    }
  }
  return nr;
}

}  // namespace freeswing::ik
