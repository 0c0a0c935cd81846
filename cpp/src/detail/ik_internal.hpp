#pragma once
// Internals shared by the ik_*.cpp files (not installed API).
#include <array>
#include <cmath>
#include <vector>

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
inline void mul_rz(Frame& F, double t) {
  const double c = std::cos(t), s = std::sin(t);
  const Eigen::Vector3d x = F.R.col(0), y = F.R.col(1);
  F.R.col(0) = c * x + s * y;
  F.R.col(1) = c * y - s * x;
}
// Rz(t)ᵀ·v
inline Eigen::Vector3d rz_t(double c, double s, const Eigen::Vector3d& v) {
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
}
inline double wrap_pi(double a) {  // → [−π, π] (cheap: one rounding)
  return a - 2 * M_PI * std::nearbyint(a * (0.5 / M_PI));
}

// Pose error (position, rotation vector) of `F` vs target: e = [p_t − p; log(R_t Rᵀ)].
Eigen::Matrix<double, 6, 1> pose_error(const Frame& target, const Frame& F);

// The closed-form subproblem on a chain of 1 + k + 2 joints (k = 2 or 3 parallel axes):
//   Rz(x)·A1·[Rz(g1)·G2·Rz(g2)(·G3·Rz(g3))]·B·Rz(y)·C·Rz(w) = Q.
// Writes candidates (x, g1..gk, y, w) to `out` (stride 6); for k = 3 they are exact solutions
// (planar 3R: two per branch), for k = 2 one per branch with a signed residual (m) `res`: the
// pair cannot place the group's end on the required circle unless res = 0.
struct Split {
  int k = 3;
  Frame A1, A1inv, G2, G3, B, Cinv;
  double sigma = 1;       // product of the group's axis signs
  Eigen::Vector3d a, bw;  // joint x's axis in its frame; B's axis pulled back
  double c1 = 0, bwbp = 0;
  Eigen::Vector3d cinv;   // C⁻¹ translation
  Eigen::Matrix3d CRt;
  // planar data of the group (xy blocks)
  Eigen::Vector2d p2, p3;
  Eigen::Matrix2d M2;
  double p2n2 = 0, p3n2 = 0, plan_alpha_d = 0;
  bool ok = false;
};
Split make_split(int k, const Frame& A1, const Frame& G2, const Frame& G3, const Frame& B,
                 const Frame& C);
// Returns the number of candidates (≤ 8), or −1 if the pose is degenerate for this method.
int split_solve(const Split& s, const Frame& Q, double (*out)[6], double* res);

// Real roots of Σ c[i] tⁱ (degree d ≤ 8), ascending; returns their count.
int poly_real_roots(const double* c, int d, double* roots);

// Damped Newton on the chain's 6×6 Jacobian from u (in place). True if the pose error dropped
// below tol in both position (m) and rotation (rad).
bool newton_polish(const ReducedChain& c, const Frame& target, double* u, double tol,
                   int max_iter = 30);

}  // namespace freeswing::ik

namespace freeswing::ik {

using Vec6 = std::array<double, 6>;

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
void multistart_solve(const ReducedChain& c, const Frame& target, int seeds, double tol,
                      std::vector<Vec6>& raw);

}  // namespace freeswing::ik
