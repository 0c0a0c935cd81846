// Every solution of any 6R chain: the elimination of Raghavan & Roth (1993) solved as a matrix
// eigenvalue problem (Manocha & Canny 1994). docs/ik.md gives the argument; in short:
//
// The chain closes a loop of six joints and six links, Rz(v1)·L1·Rz(v2)·L2·…·Rz(v6)·L6 = I, one
// link being the inverse of the pose. Then
//     Rz(v3)·L3·Rz(v4)·L4·Rz(v5)·L5 = L2⁻¹·Rz(−v2)·L1⁻¹·Rz(−v1)·L6⁻¹·Rz(−v6),
// and the position p and third column l of both sides do not depend on v6. The 14 functions
// f(p, l) = [p, l, p·p, p·l, p×l, (p·p)l − 2(p·l)p] of either side are of trigonometric degree ≤ 1
// in each of its angles (Raghavan & Roth's observation: the products of degree 2 cancel), so
//     A · m(v3, v4, v5) = B · n(v1, v2)
// with m the 27 products of (1, cos, sin) of v3, v4, v5 and n the 8 non-constant products of
// (1, cos, sin) of v1, v2. The coefficients are found exactly from the values at a 3-point grid
// per angle. The 6 rows of the left null space N of B (14×8, rank 8) eliminate v1, v2:
// N·A·m = 0. In the tangent half-angles x3, x4, x5 (times (1+x²) each) these are 6 polynomials
// of degree ≤ 2 in each variable; with the same 6 multiplied by x4 they are 12 equations
// Σ(x3)·[x4^b x5^c] = 0 (b ≤ 3, c ≤ 2), Σ(x3) = Σ0 + x3 Σ1 + x3² Σ2 a 12×12 quadratic matrix
// polynomial. Every solution makes Σ(x3) singular with the monomial vector in its kernel, so
// its x3 is an eigenvalue of the 24×24 companion matrix; all eigenvalues are computed. Each
// real one gives x4, x5 from its kernel vector, v1, v2 from B·n = A·m, v6 from the loop; Newton
// polishes the candidate on the chain. det Σ has degree 24 of which (1 + x3²)⁴ is spurious:
// ≤ 16 solutions, as a general 6R has.
//
// Which joint plays v3, and the loop's direction, is a formulation: a special geometry
// (parallel or meeting axes) can make B rank-deficient or Σ singular for every x3. The plan
// tries the twelve and keeps a regular one.
#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "ik/ik_internal.hpp"

namespace freeswing::ik {

namespace {

// The 3-point grid θg = 2πg/3 and the map from its values to the coefficients of (1, cos, sin).
constexpr double kGc[3] = {1.0, -0.5, -0.5};
constexpr double kGs[3] = {0.0, 0.86602540378443864676, -0.86602540378443864676};

inline void to_basis3(const double* f, int stride, double* a) {
  // a0 = mean, a_c = (2/3) Σ f cos, a_s = (2/3) Σ f sin
  const double f0 = f[0], f1 = f[stride], f2 = f[2 * stride];
  a[0] = (f0 + f1 + f2) / 3.0;
  a[stride] = (2.0 / 3.0) * (f0 * kGc[0] + f1 * kGc[1] + f2 * kGc[2]);
  a[2 * stride] = (2.0 / 3.0) * (f1 * kGs[1] + f2 * kGs[2]);
}

// A 3-point map f(in, stride, out) applied along each of the three axes of a 3×3×3 block (index
// 9a + 3b + c), the first axis first: grid values → coefficients, or one basis to another.
template <class F>
inline void along_three_axes(const double* in, double* out, F f) {
  double t1[27], t2[27];
  for (int b = 0; b < 3; ++b)
    for (int c = 0; c < 3; ++c) f(in + 3 * b + c, 9, t1 + 3 * b + c);
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) f(t1 + 9 * a + c, 3, t2 + 9 * a + c);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) f(t2 + 9 * a + 3 * b, 1, out + 9 * a + 3 * b);
}

inline void f14(const Eigen::Vector3d& p, const Eigen::Vector3d& l, double* f, int stride) {
  const double pp = p.dot(p), pl = p.dot(l);
  const Eigen::Vector3d x = p.cross(l);
  const Eigen::Vector3d w = pp * l - 2 * pl * p;
  f[0] = p.x(); f[stride] = p.y(); f[2 * stride] = p.z();
  f[3 * stride] = l.x(); f[4 * stride] = l.y(); f[5 * stride] = l.z();
  f[6 * stride] = pp; f[7 * stride] = pl;
  f[8 * stride] = x.x(); f[9 * stride] = x.y(); f[10 * stride] = x.z();
  f[11 * stride] = w.x(); f[12 * stride] = w.y(); f[13 * stride] = w.z();
}

// p(v) = R(v)·p0 + …, rotation part only: Rz(t) applied to a vector.
inline Eigen::Vector3d rzv(double c, double s, const Eigen::Vector3d& v) {
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

}  // namespace

// Coefficients of the 14 functions of Rz(v3)·L3·Rz(v4)·L4·Rz(v5)·L5 over the 27 products of
// (1, cos, sin) of v3, v4, v5 (index 9·i3 + 3·i4 + i5).
void general6r_lhs(const Frame& L3, const Frame& L4, const Frame& L5, G6Lhs& out) {
  double vals[14 * 27];
  const Eigen::Vector3d l5 = L5.R.col(2);
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d p5 = rzv(kGc[c], kGs[c], L5.p), z5 = rzv(kGc[c], kGs[c], l5);
    const Eigen::Vector3d p4 = L4.R * p5 + L4.p, z4 = L4.R * z5;
    for (int b = 0; b < 3; ++b) {
      const Eigen::Vector3d q4 = rzv(kGc[b], kGs[b], p4), y4 = rzv(kGc[b], kGs[b], z4);
      const Eigen::Vector3d p3 = L3.R * q4 + L3.p, z3 = L3.R * y4;
      for (int a = 0; a < 3; ++a) {
        const Eigen::Vector3d p = rzv(kGc[a], kGs[a], p3), l = rzv(kGc[a], kGs[a], z3);
        f14(p, l, vals + 9 * a + 3 * b + c, 27);
      }
    }
  }
  // grid values → basis coefficients along each of the three angles
  for (int k = 0; k < 14; ++k) {
    double t[27];
    along_three_axes(vals + 27 * k, t, to_basis3);
    for (int i = 0; i < 27; ++i) out.A(k, i) = t[i];
  }
}

// Coefficients of the 14 functions of L2⁻¹·Rz(−v2)·L1⁻¹·Rz(−v1)·L6⁻¹ over the 9 products of
// (1, cos, sin) of v1, v2 (index 3·i1 + i2).
static void general6r_rhs(const Frame& L1, const Frame& L2, const Frame& L6,
                          Eigen::Matrix<double, 14, 9>& R) {
  const Frame L1i = inv(L1), L2i = inv(L2), L6i = inv(L6);
  const Eigen::Vector3d h = L6i.p, hz = L6i.R.col(2);
  double vals[14 * 9];
  for (int a = 0; a < 3; ++a) {
    // Rz(−v1)
    const Eigen::Vector3d p1 = rzv(kGc[a], -kGs[a], h), z1 = rzv(kGc[a], -kGs[a], hz);
    const Eigen::Vector3d p2 = L1i.R * p1 + L1i.p, z2 = L1i.R * z1;
    for (int b = 0; b < 3; ++b) {
      const Eigen::Vector3d q = rzv(kGc[b], -kGs[b], p2), y = rzv(kGc[b], -kGs[b], z2);
      f14(L2i.R * q + L2i.p, L2i.R * y, vals + 3 * a + b, 9);
    }
  }
  for (int k = 0; k < 14; ++k) {
    double* v = vals + 9 * k;
    double t[9];
    for (int b = 0; b < 3; ++b) to_basis3(v + b, 3, t + b);
    for (int a = 0; a < 3; ++a) to_basis3(t + 3 * a, 1, v + 3 * a);
    for (int i = 0; i < 9; ++i) R(k, i) = v[i];
  }
}

namespace {

// Links of formulation (k, rev) for the loop of chain c closed by the pose: loop link i (0-based)
// and the chain joint and sign each formulation joint stands for.
void formulation_links(const ReducedChain& c, const Frame& Qinv, int k, bool rev, Frame* L) {
  Frame base[6];
  if (!rev) {
    for (int i = 0; i < 5; ++i) base[i] = c.A[i + 1];
    base[5] = Qinv;
  } else {
    for (int i = 0; i < 5; ++i) base[i] = inv(c.A[5 - i]);
    base[5] = inv(Qinv);
  }
  for (int i = 0; i < 6; ++i) L[i] = base[(i + k) % 6];
}

}  // namespace

void general6r_perm(int k, bool rev, int* perm, double& sign) {
  int base[6];
  for (int i = 0; i < 6; ++i) base[i] = rev ? 5 - i : i;
  for (int i = 0; i < 6; ++i) perm[i] = base[(i + k) % 6];
  sign = rev ? -1.0 : 1.0;
}

// Builds Σ0, Σ1, Σ2 for θ3 = φ + 2·atan(x) from the 6 eliminated equations E6 (6 × 27).
static void build_sigma(const Eigen::Matrix<double, 6, 27>& E6, double phi, G6Sigma& S) {
  const double cp = std::cos(phi), sp = std::sin(phi);
  S.S[0].setZero();
  S.S[1].setZero();
  S.S[2].setZero();
  for (int r = 0; r < 6; ++r) {
    // P[a3][b4][c5]: polynomial coefficients in x3, x4, x5
    double e[3][3][3];
    for (int i4 = 0; i4 < 3; ++i4)
      for (int i5 = 0; i5 < 3; ++i5) {
        const double e1 = E6(r, 3 * i4 + i5), ec = E6(r, 9 + 3 * i4 + i5),
                     es = E6(r, 18 + 3 * i4 + i5);
        e[0][i4][i5] = e1;
        e[1][i4][i5] = ec * cp + es * sp;
        e[2][i4][i5] = -ec * sp + es * cp;
      }
    // basis (1, c, s)·(1 + x²) → coefficients of (1, x, x²): 1 → (1, 0, 1), c → (1, 0, −1),
    // s → (0, 2, 0), applied along each axis
    auto conv = [](const double* in, int stride, double* out) {
      const double a = in[0], c = in[stride], s = in[2 * stride];
      out[0] = a + c;
      out[stride] = 2 * s;
      out[2 * stride] = a - c;
    };
    double P[27];
    along_three_axes(&e[0][0][0], P, conv);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int c = 0; c < 3; ++c) {
          const double v = P[9 * a + 3 * b + c];
          S.S[a](r, 3 * b + c) = v;
          S.S[a](6 + r, 3 * (b + 1) + c) = v;
        }
  }
}

bool general6r_system(const G6Plan& p, const ReducedChain& c, const Frame& target, G6System& sys) {
  const Frame Qp = mul(mul(inv(c.A[0]), target), inv(c.A[6]));
  const Frame Qinv = inv(Qp);
  Frame L[6];
  formulation_links(c, Qinv, p.k, p.rev, L);
  for (int i = 0; i < 6; ++i) sys.L[i] = L[i];
  if (p.lhs_fixed) {
    sys.A = p.lhs.A;
  } else {
    G6Lhs lhs;
    general6r_lhs(L[2], L[3], L[4], lhs);
    sys.A = lhs.A;
  }
  Eigen::Matrix<double, 14, 9> R;
  general6r_rhs(L[0], L[1], L[5], R);
  sys.A.col(0) -= R.col(0);
  sys.B = R.rightCols<8>();
  sys.qr.compute(sys.B);
  const auto& QR = sys.qr.matrixQR();
  const double r0 = std::abs(QR(0, 0)), r7 = std::abs(QR(7, 7));
  sys.rank_ratio = r0 > 0 ? r7 / r0 : 0.0;
  if (!(sys.rank_ratio > 1e-11)) return false;
  const Eigen::Matrix<double, 14, 27> QtA = sys.qr.householderQ().transpose() * sys.A;
  sys.E6 = QtA.bottomRows<6>();
  // Scale each equation to unit size (the rows are defined up to a factor).
  for (int r = 0; r < 6; ++r) {
    const double nr = sys.E6.row(r).norm();
    if (nr > 0) sys.E6.row(r) /= nr;
  }
  return true;
}

namespace {

// A kernel vector of Σ(x) (near-singular) by inverse iteration.
bool kernel_vector(const G6Sigma& S, double x, Eigen::Matrix<double, 12, 1>& v) {
  Eigen::Matrix<double, 12, 12> M = S.S[0] + x * S.S[1] + (x * x) * S.S[2];
  Eigen::PartialPivLU<Eigen::Matrix<double, 12, 12>> lu(M);
  v.setConstant(1.0);
  v(1) = 0.7;
  v(5) = -0.3;
  v(9) = 0.45;
  for (int it = 0; it < 2; ++it) {
    Eigen::Matrix<double, 12, 1> w = lu.solve(v);
    const double nw = w.norm();
    if (!(nw > 0) || !std::isfinite(nw)) {
      // An eigenvalue accurate enough to make Σ(x) singular in floating point (a zero pivot:
      // inverse iteration divides by it): the kernel from the smallest singular vector instead.
      const Eigen::JacobiSVD<Eigen::Matrix<double, 12, 12>> svd(M, Eigen::ComputeFullV);
      v = svd.matrixV().col(11);
      return v.allFinite();
    }
    v = w / nw;
  }
  return true;
}

// x4 and x5 (as angles) from a kernel vector v[3b + c] ∝ x4^b x5^c, by the ratio of the two
// largest consecutive entries (2·atan2 of the pair is valid for any sign, and at x = ∞).
void angles_from_kernel(const Eigen::Matrix<double, 12, 1>& v, double& t4, double& t5) {
  double best = -1;
  for (int b = 0; b < 3; ++b)
    for (int c = 0; c < 3; ++c) {
      const double m = v(3 * (b + 1) + c) * v(3 * (b + 1) + c) + v(3 * b + c) * v(3 * b + c);
      if (m > best) best = m, t4 = 2 * std::atan2(v(3 * (b + 1) + c), v(3 * b + c));
    }
  best = -1;
  for (int b = 0; b < 4; ++b)
    for (int c = 0; c < 2; ++c) {
      const double m = v(3 * b + c + 1) * v(3 * b + c + 1) + v(3 * b + c) * v(3 * b + c);
      if (m > best) best = m, t5 = 2 * std::atan2(v(3 * b + c + 1), v(3 * b + c));
    }
}

// True when no real solution has v3 in [a, b]: a lower bound of ‖f‖, f = E6·m(v3, v4, v5), over
// [a, b] × (the whole torus of v4, v5) stays positive. E6·m = 0 is necessary for every solution
// (it is B·n = A·m with v1, v2 eliminated), so a positive bound excludes the interval. Each row
// is of degree 1 in each angle's (1, cos, sin) and every factor is at most 1 in magnitude, so a
// second derivative along one angle is at most L_i (the 2-norm over rows of the sum of the
// hypot of each (cos, sin) coefficient pair) and a mixed one in angles i, j at most M_ij (the
// 2-norm over rows of the sum of the Frobenius norms of the 2×2 (cos, sin)_i × (cos, sin)_j
// blocks). On a box of centre c and half-widths h_i, with u = f(c)/‖f(c)‖ and J the Jacobian
// at c (Taylor with the remainder bounded):
//     ‖f‖ ≥ uᵀf ≥ ‖f(c)‖ − Σ |uᵀJ_i|·h_i − ½·Σ_ij M_ij·h_i·h_j   (M_ii = L_i).
// The v4, v5 torus is covered by cells that are split in four where that is not positive; where
// the v3 terms alone exceed ‖f(c)‖ the interval is halved instead. At most `budget` cells in all
// (false: not proven). 1e-9 is kept free for the rounding of E6 (~1e-15 of its unit rows).
bool no_root_in(const Eigen::Matrix<double, 6, 27>& E, double a, double b, int& budget) {
  // coefficient index of (i3, i4, i5) ∈ {0: 1, 1: cos, 2: sin}³
  auto at = [&](int r, int i3, int i4, int i5) { return E(r, 9 * i3 + 3 * i4 + i5); };
  double M[3][3] = {};
  for (int r = 0; r < 6; ++r) {
    double l[3][3] = {};
    for (int x = 0; x < 3; ++x)
      for (int y = 0; y < 3; ++y) {
        l[0][0] += std::hypot(at(r, 1, x, y), at(r, 2, x, y));
        l[1][1] += std::hypot(at(r, x, 1, y), at(r, x, 2, y));
        l[2][2] += std::hypot(at(r, x, y, 1), at(r, x, y, 2));
      }
    for (int x = 0; x < 3; ++x) {
      double f34 = 0, f35 = 0, f45 = 0;
      for (int p = 1; p < 3; ++p)
        for (int q = 1; q < 3; ++q) {
          f34 += at(r, p, q, x) * at(r, p, q, x);
          f35 += at(r, p, x, q) * at(r, p, x, q);
          f45 += at(r, x, p, q) * at(r, x, p, q);
        }
      l[0][1] += std::sqrt(f34);
      l[0][2] += std::sqrt(f35);
      l[1][2] += std::sqrt(f45);
    }
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) M[i][j] += l[i][j] * l[i][j];
  }
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) M[j][i] = M[i][j] = std::sqrt(M[i][j]);
  constexpr double kFree = 1e-9;
  struct Cell { double c3, h3, c4, c5, h; };
  Cell stack[512];
  int top = 0;
  constexpr int kGrid = 4;
  const double h0 = M_PI / kGrid;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      stack[top++] = {0.5 * (a + b), 0.5 * (b - a), -M_PI + (2 * i + 1) * h0,
                      -M_PI + (2 * j + 1) * h0, h0};
  // the rows at v3 = c3 and their v3-derivative over the products of (1, cos, sin) of v4, v5
  // (6×9 each), kept while cells share c3
  Eigen::Matrix<double, 6, 9> G, G3;
  double gc3 = NAN;
  while (top > 0) {
    const Cell cell = stack[--top];
    if (--budget < 0) return false;
    if (cell.c3 != gc3) {
      gc3 = cell.c3;
      const double cc = std::cos(gc3), sc = std::sin(gc3);
      G = E.leftCols<9>() + cc * E.middleCols<9>(9) + sc * E.rightCols<9>(9);
      G3 = -sc * E.middleCols<9>(9) + cc * E.rightCols<9>(9);
    }
    const double c4 = std::cos(cell.c4), s4 = std::sin(cell.c4);
    const double c5 = std::cos(cell.c5), s5 = std::sin(cell.c5);
    const double b4[3] = {1, c4, s4}, d4[3] = {0, -s4, c4};
    const double b5[3] = {1, c5, s5}, d5[3] = {0, -s5, c5};
    Eigen::Matrix<double, 9, 3> m;  // m and its derivatives along v4, v5
    for (int y = 0; y < 3; ++y)
      for (int z = 0; z < 3; ++z) {
        m(3 * y + z, 0) = b4[y] * b5[z];
        m(3 * y + z, 1) = d4[y] * b5[z];
        m(3 * y + z, 2) = b4[y] * d5[z];
      }
    Eigen::Matrix<double, 6, 4> F;  // f and its gradient along v3, v4, v5 at the centre
    F.col(0).noalias() = G * m.col(0);
    F.col(1).noalias() = G3 * m.col(0);
    F.rightCols<2>().noalias() = G * m.rightCols<2>();
    const double f = F.col(0).norm();
    if (f <= kFree) return false;  // a root
    const double h[3] = {cell.h3, cell.h, cell.h};
    double g[3];
    for (int i = 0; i < 3; ++i) g[i] = std::abs(F.col(0).dot(F.col(i + 1))) / f;
    double lower = f, lower3 = f - g[0] * h[0] - 0.5 * M[0][0] * h[0] * h[0];
    for (int i = 0; i < 3; ++i) {
      lower -= g[i] * h[i];
      for (int j = 0; j < 3; ++j) lower -= 0.5 * M[i][j] * h[i] * h[j];
    }
    if (lower > kFree) continue;
    if (top + 4 > 512) return false;  // too deep: not proven
    if (lower3 <= 0.5 * f) {  // the v3 terms dominate: halve the cell in v3
      if (!(cell.h3 > 1e-9)) return false;
      const double hh = 0.5 * cell.h3;
      stack[top++] = {cell.c3 - hh, hh, cell.c4, cell.c5, cell.h};
      stack[top++] = {cell.c3 + hh, hh, cell.c4, cell.c5, cell.h};
      continue;
    }
    const double hh = 0.5 * cell.h;
    for (int t4 = -1; t4 <= 1; t4 += 2)
      for (int t5 = -1; t5 <= 1; t5 += 2)
        stack[top++] = {cell.c3, cell.h3, cell.c4 + t4 * hh, cell.c5 + t5 * hh, hh};
  }
  return true;
}

}  // namespace

bool make_general6r(const ReducedChain& c, G6Plan& p) {
  p.ok = false;
  if (c.m != 6) return false;
  // Two synthetic poses of the chain (fixed angles: deterministic) and a generic x3.
  const double us[2][6] = {{0.31, -1.17, 0.83, 2.05, -0.46, 1.39},
                           {-2.21, 0.57, -1.61, -0.73, 2.67, -1.93}};
  Frame poses[2];
  for (int s = 0; s < 2; ++s) poses[s] = chain_fk(c, us[s]);
  double best = 0;
  // Formulations with the pose among the eliminated links first (their v3..v5 side is fixed).
  const int order[6] = {5, 4, 0, 1, 2, 3};
  for (int oi = 0; oi < 6; ++oi)
    for (int rv = 0; rv < 2; ++rv) {
      G6Plan q;
      q.k = order[oi];
      q.rev = rv == 1;
      q.lhs_fixed = false;
      double score = 1;
      for (int s = 0; s < 2 && score > best; ++s) {
        G6System sys;
        if (!general6r_system(q, c, poses[s], sys)) { score = 0; break; }
        G6Sigma S;
        build_sigma(sys.E6, 0.0, S);
        for (double x : {0.37, -1.9}) {
          const Eigen::Matrix<double, 12, 12> M = S.S[0] + x * S.S[1] + x * x * S.S[2];
          const Eigen::JacobiSVD<Eigen::Matrix<double, 12, 12>> svd(M);
          const auto& sv = svd.singularValues();
          score = std::min(score, std::min(sys.rank_ratio, sv(11) / sv(0)));
        }
      }
      if (score > best) {
        best = score;
        p.k = q.k;
        p.rev = q.rev;
      }
      if (best > 1e-3) break;  // good enough: stop early (plans are built per lock angle)
    }
  p.score = best;
  if (!(best > 1e-9)) return false;
  p.lhs_fixed = p.k == 5 || p.k == 4 || p.k == 0;
  if (p.lhs_fixed) {
    Frame L[6];
    formulation_links(c, Frame(), p.k, p.rev, L);  // L3..L5 do not hold the pose
    general6r_lhs(L[2], L[3], L[4], p.lhs);
  }
  double L = 1;
  for (int i = 1; i < 6; ++i) L += c.A[i].p.norm();
  p.scale = L;
  general6r_perm(p.k, p.rev, p.perm, p.sign);
  p.ok = true;
  return true;
}

void general6r_solve(const G6Plan& p, const ReducedChain& c, const Frame& target, double tol,
                     std::vector<Vec6>& raw, G6Status& st, G6Scratch& sc) {
  st = G6Status{};
  G6System& sys = sc.sys;
  if (!general6r_system(p, c, target, sys)) {
    st.degenerate = true;
    return;
  }
  // θ3 = φ + 2·atan(x): φ chosen so that Σ2 (θ3 = φ + π) is well conditioned.
  G6Sigma& S = sc.sigma;
  Eigen::PartialPivLU<Eigen::Matrix<double, 12, 12>>& lu = sc.lu;
  double phi = 0;
  bool regular = false;
  for (int t = 0; t < 4 && !regular; ++t) {
    phi = 0.9 * t;
    build_sigma(sys.E6, phi, S);
    lu.compute(S.S[2]);
    const auto& U = lu.matrixLU();
    double umax = 0, umin = INFINITY;
    for (int i = 0; i < 12; ++i) {
      umax = std::max(umax, std::abs(U(i, i)));
      umin = std::min(umin, std::abs(U(i, i)));
    }
    regular = umin > 1e-9 * umax;
  }
  if (!regular) {
    st.degenerate = true;  // Σ singular for every x3 (a continuum) or a degenerate pose
    return;
  }
  Eigen::Matrix<double, 24, 24>& C = sc.companion;
  C.setZero();
  C.topRightCorner<12, 12>().setIdentity();
  C.bottomLeftCorner<12, 12>() = -lu.solve(S.S[0]);
  C.bottomRightCorner<12, 12>() = -lu.solve(S.S[1]);
  if (!companion_eigenvalues(C, sc.ev)) {  // rare (xArm7 J4: 1 pose in 10 000): Eigen's Schur
    const Eigen::EigenSolver<Eigen::Matrix<double, 24, 24>> es(C, false);
    if (es.info() != Eigen::Success) {
      st.degenerate = true;
      return;
    }
    for (int i = 0; i < 24; ++i) sc.ev[i] = es.eigenvalues()(i);
  }
  const std::complex<double>* ev = sc.ev;
  // Real eigenvalues (within the accuracy of a near-double root) in ascending order, and the
  // near-real complex pairs (one of each): on a near-degenerate geometry (axes that meet only to
  // ~1 µm) a real root can come out as a pair with |Im θ3| up to ~1e-2 rad. Those are only extra
  // candidates (Newton decides); the certificate counts the real ones. Angles compare in θ3,
  // not in x3 = tan((θ3 − φ)/2): near the seam θ3 = φ + π, x3 is huge and an x-window
  // proportional to 1 + x3² would join every root into one cluster.
  double xs[24], xn[12], imn[12];  // imn: |Im θ3| of each near-real pair
  int nx = 0, nn = 0;
  for (int i = 0; i < 24; ++i) {
    const double a = ev[i].real(), b = ev[i].imag();
    if (!std::isfinite(a)) continue;
    // |Im θ3| ≤ 4e-4 rad: real. A near-double root that rounding turned into a pair a ± ib is
    // tried at a + b and a − b (its two real roots, if it has them, lie about that far apart):
    // at a alone both candidates start between the roots, where Newton can stall near the fold.
    if (std::abs(b) <= 2e-4 * (1 + a * a)) xs[nx++] = a + b;
    else if (b > 0 && b <= 1e-2 * (1 + a * a) && nn < 12) {  // |Im θ3| ≤ 2e-2 rad
      imn[nn] = 2 * b / (1 + a * a);
      xn[nn++] = a;
    }
  }
  std::sort(xs, xs + nx);
  st.eigen_real = nx;
  double ts[24];  // θ3 − φ of each real eigenvalue, ascending
  for (int i = 0; i < nx; ++i) ts[i] = 2 * std::atan(xs[i]);
  const size_t raw0 = raw.size();
  sc.deferred.clear();
  const Frame* L = sys.L;
  for (int i = 0; i < nx + nn; ++i) {
    const bool real = i < nx;
    const double x = real ? xs[i] : xn[i - nx];
    // A cluster (a multiple eigenvalue: two solutions with one v3, or a double root): its
    // kernel is spanned by the smallest singular vectors; each is a candidate (Newton decides).
    int kdim = 1;
    while (real && i + kdim < nx && ts[i + kdim] - ts[i] <= 2e-6) ++kdim;
    Eigen::Matrix<double, 12, 1> vs[4];
    int nv = 0;
    if (kdim == 1) {
      if (kernel_vector(S, x, vs[0])) nv = 1;
    } else {
      const Eigen::Matrix<double, 12, 12> M = S.S[0] + x * S.S[1] + x * x * S.S[2];
      const Eigen::JacobiSVD<Eigen::Matrix<double, 12, 12>> svd(M, Eigen::ComputeFullV);
      const int kk = std::min(kdim, 4);
      // The kernel's monomial vectors w(x4, x5) are the common eigenvectors of the shifts
      // x4: w[b][c] → w[b+1][c] and x5: w[b][c] → w[b][c+1] written on the kernel basis; a
      // generic combination of the two separates solutions that share x4 (or x5).
      Eigen::Matrix<double, 12, Eigen::Dynamic> V = svd.matrixV().rightCols(kk);
      Eigen::MatrixXd lo4(9, kk), hi4(9, kk), lo5(8, kk), hi5(8, kk);
      for (int b = 0; b < 3; ++b)
        for (int cc = 0; cc < 3; ++cc) {
          lo4.row(3 * b + cc) = V.row(3 * b + cc);
          hi4.row(3 * b + cc) = V.row(3 * (b + 1) + cc);
        }
      for (int b = 0; b < 4; ++b)
        for (int cc = 0; cc < 2; ++cc) {
          lo5.row(2 * b + cc) = V.row(3 * b + cc);
          hi5.row(2 * b + cc) = V.row(3 * b + cc + 1);
        }
      const Eigen::MatrixXd Msh = lo4.colPivHouseholderQr().solve(hi4) +
                                  0.6180339887 * lo5.colPivHouseholderQr().solve(hi5);
      Eigen::EigenSolver<Eigen::MatrixXd> es2(Msh, true);
      for (int j = 0; j < kk; ++j) {
        const Eigen::VectorXcd a = es2.eigenvectors().col(j);
        Eigen::Matrix<std::complex<double>, 12, 1> w = V.cast<std::complex<double>>() * a;
        int im = 0;
        for (int r = 1; r < 12; ++r)
          if (std::abs(w(r)) > std::abs(w(im))) im = r;
        w /= w(im);
        vs[nv++] = w.real();
      }
      for (int j = 0; j < kk && nv < 4; ++j) vs[nv++] = V.col(j);  // and the raw basis
      i += kdim - 1;
    }
    for (int j = 0; j < nv; ++j) {
      double v[6];
      v[2] = phi + 2 * std::atan(x);
      angles_from_kernel(vs[j], v[3], v[4]);
      // v1, v2 from B·n = A·m(v3, v4, v5)
      double b3[3] = {1, std::cos(v[2]), std::sin(v[2])}, b4[3] = {1, std::cos(v[3]), std::sin(v[3])},
             b5[3] = {1, std::cos(v[4]), std::sin(v[4])};
      Eigen::Matrix<double, 27, 1> m;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          for (int cc = 0; cc < 3; ++cc) m(9 * a + 3 * b + cc) = b3[a] * b4[b] * b5[cc];
      // Far from the eliminated equations (unit rows): a spurious eigenvalue's kernel vector is
      // no monomial vector (those of the solutions meet the rows to ~1e-5, an ill-conditioned
      // one to ~1e-2). Newton is deferred: left unmatched, the certificate must prove the
      // eigenvalue spurious (no_root_in); if it does not, the candidate is polished after all.
      const bool defer = real && (sys.E6 * m).norm() > 0.2;
      const Eigen::Matrix<double, 14, 1> rhs = sys.A * m;
      const Eigen::Matrix<double, 8, 1> n = sys.qr.solve(rhs);
      // n = [c2, s2, c1, c1c2, c1s2, s1, s1c2, s1s2]
      v[1] = std::atan2(n(1), n(0));
      const double c2 = std::cos(v[1]), s2 = std::sin(v[1]);
      v[0] = std::atan2(n(5) + n(6) * c2 + n(7) * s2, n(2) + n(3) * c2 + n(4) * s2);
      // v6 from the loop: Rz(v6) = (Rz(v1)·L1·…·Rz(v5)·L5)⁻¹·L6⁻¹
      Frame X = rz(v[0]);
      for (int q = 0; q < 5; ++q) {
        X = mul(X, L[q]);
        if (q < 4) mul_rz(X, v[q + 1]);
      }
      const Eigen::Matrix3d R6 = X.R.transpose() * L[5].R.transpose();
      v[5] = std::atan2(R6(1, 0), R6(0, 0));
      Vec6 u;
      for (int q = 0; q < 6; ++q) u[p.perm[q]] = p.sign * v[q];
      ++st.candidates;
      if (defer) sc.deferred.push_back(u);
      else if (newton_polish(c, target, u.data(), tol, 12)) raw.push_back(u);
    }
  }
  // The certificate: every real eigenvalue is the x3 of a distinct verified solution (a cluster
  // of k eigenvalues needs k distinct solutions with that x3). Otherwise an eigenvalue is a
  // double root (a singular pose), a near-real complex pair, or a candidate Newton lost:
  // complete = false.
  std::vector<Vec6>& sol = sc.sol;
  sol.clear();
  for (size_t r = raw0; r < raw.size(); ++r) {
    bool dup = false;
    for (const Vec6& w : sol) {
      double d = 0;
      for (int q = 0; q < 6; ++q) d = std::max(d, std::abs(wrap_pi(raw[r][q] - w[q])));
      if (d < 1e-7) { dup = true; break; }
    }
    if (!dup) sol.push_back(raw[r]);
  }
  std::vector<char>& used = sc.used;
  used.assign(sol.size(), 0);
  int matched = 0;
  bool hit[24];
  for (int i = 0; i < nx; ++i) {
    hit[i] = false;
    for (size_t r = 0; r < sol.size(); ++r) {
      if (used[r]) continue;
      const double t3 = wrap_pi(p.sign * sol[r][p.perm[2]] - phi);
      if (std::abs(wrap_pi(t3 - ts[i])) <= 2e-5) {
        used[r] = 1;
        hit[i] = true;
        ++matched;
        break;
      }
    }
  }
  // and every distinct verified solution is one of them (a solution found from a near-real
  // complex pair means the eigenvalues are not accurate enough to prove anything).
  const bool all_sols = matched == static_cast<int>(sol.size());
  // A real eigenvalue no verified solution accounts for is accounted for when no real solution
  // has v3 within kExclude of it (no_root_in): a spurious root of the elimination. Special
  // geometry carries such roots (xArm7 J4, whose shoulder axes miss by 1 µm: eight at J2 = 0
  // and π, where no real solution is). Unmatched eigenvalues closer than 2·kExclude share one
  // interval. Where the bound fails (a root Newton lost, a double root) the pose stays
  // uncertified.
  st.excluded = 0;
  if (all_sols && matched < nx) {
    constexpr double kExclude = 4e-3;  // rad: 10× the accuracy taken for a near-double root
    double lo[36], hi[36];  // intervals in θ3 − φ, ascending
    int nw = 0, count = 0;
    for (int i = 0; i < nx; ++i) {
      if (hit[i]) continue;
      int j = i;
      while (j + 1 < nx && !hit[j + 1] && ts[j + 1] - ts[j] <= 2 * kExclude) ++j;
      lo[nw] = ts[i] - kExclude;
      hi[nw++] = ts[j] + kExclude;
      count += j - i + 1;
      i = j;
    }
    // Near-real complex pairs whose candidates gave no solution (every solution matched a real
    // eigenvalue): on a geometry whose elimination carries spurious roots, rounding may also
    // have split a real (near-double) root into such a pair (xArm7 J4: a real root came out
    // with |Im θ3| = 2e-3 rad), so the interval around its real part, widened by twice the
    // imaginary part, must hold no real solution either.
    for (int k = 0; k < nn; ++k) {
      const double t = 2 * std::atan(xn[k]), r = kExclude + 2 * imn[k];
      int w = 0;
      while (w < nw && hi[w] < t - r) ++w;  // insert in order, joining overlaps
      if (w < nw && lo[w] <= t + r) {
        lo[w] = std::min(lo[w], t - r);
        hi[w] = std::max(hi[w], t + r);
        while (w + 1 < nw && lo[w + 1] <= hi[w]) {
          hi[w] = std::max(hi[w], hi[w + 1]);
          for (int v = w + 1; v + 1 < nw; ++v) lo[v] = lo[v + 1], hi[v] = hi[v + 1];
          --nw;
        }
      } else {
        for (int v = nw; v > w; --v) lo[v] = lo[v - 1], hi[v] = hi[v - 1];
        lo[w] = t - r;
        hi[w] = t + r;
        ++nw;
      }
    }
    // the first and last intervals meet across θ3 − φ = ±π: one interval
    if (nw > 1 && lo[0] + 2 * M_PI <= hi[nw - 1]) {
      hi[nw - 1] = hi[0] + 2 * M_PI;
      for (int w = 1; w < nw; ++w) lo[w - 1] = lo[w], hi[w - 1] = hi[w];
      --nw;
    }
    bool ok = true;
    for (int w = 0; w < nw && ok; ++w)  // an interval that holds a solution: no proof (fast)
      for (const Vec6& x : sol) {
        double t = wrap_pi(p.sign * x[p.perm[2]] - phi);
        if (t < lo[w]) t += 2 * M_PI;
        if (t <= hi[w]) ok = false;
      }
    int budget = 4000;  // cells of the bound, for all intervals of the pose
    for (int w = 0; w < nw && ok; ++w) ok = no_root_in(sys.E6, phi + lo[w], phi + hi[w], budget);
    if (ok) st.excluded = count;
    st.complete = ok;
  } else {
    st.complete = all_sols && matched == nx;
  }
  if (!st.complete)
    for (Vec6 u : sc.deferred)
      if (newton_polish(c, target, u.data(), tol, 12)) raw.push_back(u);
}

}  // namespace freeswing::ik
