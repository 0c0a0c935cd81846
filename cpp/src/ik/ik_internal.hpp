#pragma once
// Internals shared by the ik_*.cpp files (not installed API).
#include <array>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Eigenvalues>

#include "freeswing/ik/ik.hpp"

namespace freeswing::ik {

inline Frame mul(const Frame& a, const Frame& b) {
  Frame r;
  r.R.noalias() = a.R * b.R;
  r.p.noalias() = a.R * b.p;
  r.p += a.p;
  return r;
}
inline Frame inv(const Frame& a) {
  Frame r;
  r.R = a.R.transpose();
  r.p.noalias() = -(r.R * a.p);
  return r;
}
inline Frame rz(double t) {
  Frame r;
  const double c = std::cos(t), s = std::sin(t);
  r.R << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}
// F ← F · Rz(t)
inline void mul_rz_cs(Frame& F, double c, double s) {  // F ← F · Rz(t), c = cos t, s = sin t
  const Eigen::Vector3d x = F.R.col(0), y = F.R.col(1);
  F.R.col(0) = c * x + s * y;
  F.R.col(1) = c * y - s * x;
}
inline void mul_rz(Frame& F, double t) { mul_rz_cs(F, std::cos(t), std::sin(t)); }
// Rz(t)ᵀ·v
inline Eigen::Vector3d rz_t(double c, double s, const Eigen::Vector3d& v) {
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
}
inline double wrap_pi(double a) {  // → [−π, π] (cheap: one inline rounding, no libm call)
  const double t = a * (0.5 / M_PI);
  if (!(std::abs(t) < 4e18)) return a;  // NaN / Inf / absurd: left as is
  return a - 2 * M_PI * static_cast<double>(static_cast<long long>(t + (t >= 0 ? 0.5 : -0.5)));
}

// chain_fk from the cosine and sine of each free joint, cs = [c0, s0, c1, s1, …].
Frame chain_fk_cs(const ReducedChain& c, const double* cs);

// Pose error (position, rotation vector) of `F` vs target: e = [p_t − p; log(R_t Rᵀ)].
Eigen::Matrix<double, 6, 1> pose_error(const Frame& target, const Frame& F);

// The closed-form subproblem on a chain of 1 + k + 2 joints (k = 2 or 3 parallel axes):
//   Rz(x)·A1·[Rz(g1)·G2·Rz(g2)(·G3·Rz(g3))]·B·Rz(y)·C·Rz(w) = Q.
// Writes candidates (x, g1..gk, y, w) to `out` (stride 6); for k = 3 they are exact solutions
// (planar 3R: two per branch), for k = 2 one per branch with a signed residual (m) `res`: the
// pair cannot place the group's end on the required circle unless res = 0.
struct Split {
  int k = 3;
  Frame A1, A1inv, G2, G3, B, Binv, Cinv;
  double sigma = 1;       // product of the group's axis signs
  Eigen::Vector3d a, bw;  // joint x's axis in its frame; B's axis pulled back
  double c1 = 0, bwbp = 0;
  Eigen::Vector3d cinv;   // C⁻¹ translation
  Eigen::Matrix3d CRt;
  // planar data of the group (xy blocks)
  Eigen::Vector2d p2, p3;
  Eigen::Matrix2d M2;
  double p2n2 = 0, p3n2 = 0, plan_alpha_d = 0;
  double al = 0, be = 0, rho = 0, base = 0;  // the elbow: (M2ᵀp2)·p3, its cross, hypot, angle
  // G2.R = Rz(a2)·F2, G3.R = Rz(a3)·F3 with F = diag(1, σ, σ): the group's rotation is
  // Rz(g1 + a2 + σ2·(g2 + a3 + σ3·g3))·F2·F3, which gives g3 from the group's end frame
  double sig2 = 1, sig3 = 1, a2 = 0, a3 = 0, ca2 = 1, sa2 = 0, ca3 = 1, sa3 = 0;
  Eigen::Vector3d binv_x;  // B⁻¹.R·e_x
  bool ok = false;
};
Split make_split(int k, const Frame& A1, const Frame& G2, const Frame& G3, const Frame& B,
                 const Frame& C);
// Returns the number of candidates (≤ 8), or −1 if the pose is degenerate for this method.
// cs (optional, k = 3): the cosine and sine of each output angle, [c0, s0, …, c5, s5].
int split_solve(const Split& s, const Frame& Q, double (*out)[6], double* res,
                double (*cs)[12] = nullptr);

// Real roots of Σ c[i] tⁱ (degree d ≤ 8), ascending; returns their count.
int poly_real_roots(const double* c, int d, double* roots);

// Damped Newton on the chain's 6×6 Jacobian from u (in place). True if the pose error dropped
// below tol in both position (m) and rotation (rad).
bool newton_polish(const ReducedChain& c, const Frame& target, double* u, double tol,
                   int max_iter = 30);

}  // namespace freeswing::ik

namespace freeswing::ik {

using Vec6 = std::array<double, 6>;

// Roots of e0 + e1·cos u + e2·sin u = 0 (≤ 2). Returns the count, or −1 when the equation holds
// for every u (|e0|, |e1|, |e2| ≤ eps). A tangency within 1e-9 is one (double) root.
int trig1_roots(double e0, double e1, double e2, double eps, double* u);
// Roots of a trigonometric polynomial of degree 2 given by its samples at y = jπ/4 (j = 0..7):
// the quartic in tan((y − φ)/2), centred so that no root escapes to infinity. Returns the count,
// or −1 when the samples are ≤ eps (F ≡ 0).
int trig2_roots(const double* Fs, double eps, double* y);
// z ∈ R² with c·z = g and |z| = r (a line meets a circle): ≤ 2 solutions, or −1 if c ≈ 0.
int line_circle(const Eigen::Vector2d& c, double g, double r, Eigen::Vector2d* z);

// The angles u of the 3R positioning's one equation (a SphericalPlan or EndPairPlan: a, b, det,
// kcase, lambda), given e = eval(cos u, sin u) with the point e.m and e.g1, e.g2. kcase 0: the
// quartic |adj·g|² = det²·|m_xy|² from its samples at jπ/4; otherwise one degree-1 equation,
// g2 = 0 (axes 0 ∥ 1) or g1 − λ·g2 = 0 (K singular), ≡ 0 below eps1. ≤ 4 roots; −1: no
// equation fixes u.
template <class Plan, class Eval>
int position_angle_roots(const Plan& p, Eval eval, double eps1, double* us) {
  if (p.kcase == 0) {
    constexpr double kC[8] = {1, M_SQRT1_2, 0, -M_SQRT1_2, -1, -M_SQRT1_2, 0, M_SQRT1_2};
    constexpr double kS[8] = {0, M_SQRT1_2, 1, M_SQRT1_2, 0, -M_SQRT1_2, -1, -M_SQRT1_2};
    double Fs[8], scale = 0;
    for (int j = 0; j < 8; ++j) {
      const auto e = eval(kC[j], kS[j]);
      const Eigen::Vector2d ag(p.a.y() * e.g1 - p.b.y() * e.g2, -p.a.x() * e.g1 + p.b.x() * e.g2);
      Fs[j] = ag.squaredNorm() - p.det * p.det * e.m.template head<2>().squaredNorm();
      scale += ag.squaredNorm() + p.det * p.det * e.m.squaredNorm();
    }
    return trig2_roots(Fs, 1e-13 * scale, us);
  }
  double E[4];
  const double cs[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  for (int j = 0; j < 4; ++j) {
    const auto e = eval(cs[j][0], cs[j][1]);
    E[j] = p.kcase == 1 ? e.g2 : e.g1 - p.lambda * e.g2;
  }
  return trig1_roots(0.25 * (E[0] + E[1] + E[2] + E[3]), 0.5 * (E[0] - E[2]), 0.5 * (E[1] - E[3]), eps1, us);
}
// At a root u (e = eval(cos u, sin u), r = |e.m_xy|): the xy z of the positioned point, adj·g / det
// (kcase 0), or where the degree-1 case's line meets the circle |z| = r. The count (≤ 2), or −1
// when the line is degenerate.
template <class Plan, class G>
int position_xy(const Plan& p, const G& e, double r, Eigen::Vector2d* z) {
  if (p.kcase == 0) {
    z[0] = Eigen::Vector2d(p.a.y() * e.g1 - p.b.y() * e.g2, -p.a.x() * e.g1 + p.b.x() * e.g2) / p.det;
    return 1;
  }
  return p.kcase == 1 ? line_circle(p.b.template head<2>(), e.g1, r, z) : line_circle(p.a.template head<2>(), e.g2, r, z);
}

// Spherical wrist: free joints 4, 5, 6 of the chain meet at one point W (Pieper). W's position
// fixes joints 1–3 (a 3R positioning problem: a quartic, or two trig. equations of degree 1
// when joints 1 and 2 meet or are parallel); the wrist's three rotations then follow in closed
// form. A free parameter (joints 1–3 all through one point, a wrist at its singularity, W on
// axis 1) is a continuum: it is sampled and reported.
struct SphericalPlan {
  bool ok = false;
  Frame A[7];
  Eigen::Vector3d w_tip;  // W in the tip frame
  Eigen::Vector3d p3;     // W in the frame of joint 3 (after its rotation)
  Eigen::Vector3d a, b;   // axis 1 and A1's origin seen from frame 1
  double det = 0, lambda = 0;
  int kcase = 0;          // 0: quartic, 1: axes 1 ∥ 2, 2: one equation in u3 alone
  double scale = 1;       // a length of the chain (tolerances)
  bool exact = true;      // the axes meet to rounding (not snapped within kGeomTol)
};
bool make_spherical(const ReducedChain& c, SphericalPlan& p);

// A closed-form plan's start (SphericalPlan, EndPairPlan): not ok, and the chain's frames copied;
// false for a chain that is not 6 joints.
template <class Plan>
bool begin_plan(const ReducedChain& c, Plan& p) {
  p.ok = false;
  if (c.m != 6) return false;
  for (int i = 0; i < 7; ++i) p.A[i] = c.A[i];
  return true;
}
// The length scale of a 6-joint chain's tolerances: 1 + the lengths of its inner offsets (m).
inline double chain_scale(const ReducedChain& c) {
  double L = 1;
  for (int i = 1; i < 6; ++i) L += c.A[i].p.norm();
  return L;
}
// Point where axis z of a frame meets the axis of the next joint (A: next frame), at height s on
// z, missing it by `miss`; false if the axes are parallel or miss by more than tol.
inline bool meet_next(const Frame& A, double tol, double& s, double& miss) {
  const Eigen::Vector3d d = A.R.col(2);
  const Eigen::Vector2d dxy = d.head<2>();
  if (dxy.squaredNorm() < 1e-16) return false;
  const double t = -A.p.head<2>().dot(dxy) / dxy.squaredNorm();
  miss = (A.p.head<2>() + t * dxy).norm();
  if (miss > tol) return false;
  s = A.p.z() + t * d.z();
  return true;
}
struct SphericalStatus {
  bool continuum = false, degenerate = false;
};
// Appends candidates (unpolished) to `out`; `samples` per free parameter of a continuum.
// cs (optional): the cosine and sine of each candidate's angles, [c0, s0, …, c5, s5].
using Cs6 = std::array<double, 12>;
void spherical_solve(const SphericalPlan& p, const Frame& target, int samples,
                     std::vector<Vec6>& out, SphericalStatus& st, std::vector<Cs6>* cs = nullptr);

// The 1-D sweep plan: the swept joint is the first (first = true) or last joint of a 6-chain
// whose other five joints have the pattern [1][parallel pair][2] of Split (k = 2).
struct SweepPlan {
  bool first = true;
  Split split;
  Frame A0inv, A6inv, Ainv;  // Ainv: A1⁻¹ (first) or A5⁻¹ (last)
};
bool make_sweep(const ReducedChain& c, bool first, SweepPlan& plan);

struct SweepScratch {
  std::vector<double> cand;  // per sample: up to 4 candidates × (6 angles + residual)
  std::vector<int> count, next, prev;
};
// Appends raw (unwrapped, polished) solutions of `c` for `target`.
void sweep_solve(const SweepPlan& plan, const ReducedChain& c, const Frame& target, int samples,
                 double tol, std::vector<Vec6>& raw, SweepScratch& scratch);
// The branch following of a sweep, given sc.cand / sc.count (N samples, ≤ 4 candidates of
// 6 angles + a signed residual each): seeds at sign changes, |r| minima and branch ends,
// Newton-polished on `c`; appends raw solutions.
void sweep_branches(const ReducedChain& c, const Frame& target, int N, double tol,
                    std::vector<Vec6>& raw, SweepScratch& sc);

// End-pair sweep: the first two free axes meet at a point S. Sweeping the last joint, the
// middle three position S seen from the tip (the 3R positioning of SphericalPlan) and the
// orientation leaves one residual per branch: the angle between axes 0 and 1.
struct EndPairPlan {
  bool ok = false;
  Frame A[7];
  Eigen::Vector3d S;      // the meeting point, base frame
  Eigen::Vector3d s1;     // S in frame 1 (after u1)
  Eigen::Vector3d a, b;   // position subproblem: axis u2 and A3's origin seen from frame 3
  double det = 0, lambda = 0, scale = 1, cos01 = 0;
  int kcase = 0;
};
bool make_endpair(const ReducedChain& c, EndPairPlan& p);
void endpair_solve(const EndPairPlan& p, const ReducedChain& c, const Frame& target, int samples,
                   double tol, std::vector<Vec6>& raw, SweepScratch& scratch);

// General 6R (ik_general6r.cpp): the Raghavan–Roth elimination as a 24×24 eigenvalue problem.
struct G6Lhs {
  Eigen::Matrix<double, 14, 27> A;  // 14 functions × products of (1, cos, sin) of v3, v4, v5
};
struct G6Plan {
  bool ok = false;
  int k = 5;               // formulation: loop links rotated by k …
  bool rev = false;        // … of the chain or of its inverse
  bool lhs_fixed = false;  // the pose is not among L3..L5: their coefficients are precomputed
  G6Lhs lhs;
  double score = 0;        // regularity on synthetic poses (min relative singular value)
  double scale = 1;
  int perm[6] = {0, 1, 2, 3, 4, 5};  // formulation joint i is chain joint perm[i] …
  double sign = 1;                   // … times sign
};
struct G6System {
  Frame L[6];
  Eigen::Matrix<double, 14, 27> A;  // A·m(v3..v5) = B·n(v1, v2), the constant moved into A
  Eigen::Matrix<double, 14, 8> B;
  Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 14, 8>> qr;
  Eigen::Matrix<double, 6, 27> E6;  // the left null space of B applied to A
  double rank_ratio = 0;
};
struct G6Sigma {
  Eigen::Matrix<double, 12, 12> S[3];  // Σ(x) = S0 + x·S1 + x²·S2
};
struct G6Status {
  bool degenerate = false;  // B rank-deficient or Σ singular for every x at this pose
  bool complete = false;    // every real eigenvalue is accounted for by a verified solution
  int candidates = 0, eigen_real = 0;
  int excluded = 0;         // real eigenvalues proven to carry no real solution (no_root_in)
};
struct G6Scratch {
  G6System sys;
  G6Sigma sigma;
  Eigen::PartialPivLU<Eigen::Matrix<double, 12, 12>> lu;
  Eigen::Matrix<double, 24, 24> companion;
  std::complex<double> ev[24];  // the companion matrix's eigenvalues
  std::vector<Vec6> sol;
  std::vector<char> used;
  std::vector<Vec6> deferred;  // candidates far from the eliminated equations (Newton deferred)
};
// Every eigenvalue of the general 6R's companion matrix (ik_eigenvalues.cpp); false when the
// QR iteration does not converge.
bool companion_eigenvalues(const Eigen::Matrix<double, 24, 24>& C, std::complex<double>* ev);
void general6r_lhs(const Frame& L3, const Frame& L4, const Frame& L5, G6Lhs& out);
void general6r_perm(int k, bool rev, int* perm, double& sign);
// The eliminated system of formulation p at `target`; false if B is rank-deficient.
bool general6r_system(const G6Plan& p, const ReducedChain& c, const Frame& target, G6System& sys);
// Picks a regular formulation for the chain (tested on synthetic poses); false if none is.
bool make_general6r(const ReducedChain& c, G6Plan& p);
// Appends the polished solutions (raw, chain angles) of every real eigenvalue.
void general6r_solve(const G6Plan& p, const ReducedChain& c, const Frame& target, double tol,
                     std::vector<Vec6>& raw, G6Status& st, G6Scratch& sc);

void multistart_solve(const ReducedChain& c, const Frame& target, int seeds, double tol,
                      std::vector<Vec6>& raw);

}  // namespace freeswing::ik
