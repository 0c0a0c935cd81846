#pragma once
// The whole arm's inverse dynamics (recursive Newton-Euler) written once for any scalar: double
// (tested against KDL's full model) and casadi::SX (the ocp controller differentiates it by
// automatic differentiation). From the robot's canonical form (core/robot.hpp):
//   T(q) = P0 · Rz(q1) · P1 · … · Rz(qn) · Pn,   link i's inertia in its body frame (after Rz(qi))·Ei,
// the same data KDL's chain is built from. Gravity enters as a base acceleration −g.
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <vector>

#include "freeswing/core/robot.hpp"

namespace freeswing {

// Per joint i (0-based): the fixed transform before Rz(qi) (P0 = base for i = 0) and link i's
// mass, COM and inertia about the COM in the frame just after Rz(qi).
struct ChainRneaData {
  std::vector<Eigen::Matrix3d> R;  // rotation of P_{i}
  std::vector<Eigen::Vector3d> p;  // translation of P_{i}
  std::vector<double> mass;
  std::vector<Eigen::Vector3d> com;
  std::vector<Eigen::Matrix3d> inertia;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // base frame, m/s²
  int n() const { return static_cast<int>(mass.size()); }
};

ChainRneaData chain_rnea_data(const Robot& robot, const Eigen::Vector3d& gravity = Eigen::Vector3d::Zero());

namespace rnea_detail {
template <class S> using V3 = std::array<S, 3>;
template <class S> V3<S> cross(const V3<S>& a, const V3<S>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
template <class S> V3<S> add(const V3<S>& a, const V3<S>& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
// R x and Rᵀ x with R a rotation whose entries are S (built from a constant matrix and Rz(q)).
template <class S> using M3 = std::array<std::array<S, 3>, 3>;
template <class S> V3<S> mul(const M3<S>& R, const V3<S>& x) {
  V3<S> y;
  for (int r = 0; r < 3; ++r) y[r] = R[r][0] * x[0] + R[r][1] * x[1] + R[r][2] * x[2];
  return y;
}
template <class S> V3<S> tmul(const M3<S>& R, const V3<S>& x) {
  V3<S> y;
  for (int c = 0; c < 3; ++c) y[c] = R[0][c] * x[0] + R[1][c] * x[1] + R[2][c] * x[2];
  return y;
}
template <class S> V3<S> cmul(const Eigen::Matrix3d& A, const V3<S>& x) {
  V3<S> y;
  for (int r = 0; r < 3; ++r) y[r] = A(r, 0) * x[0] + A(r, 1) * x[1] + A(r, 2) * x[2];
  return y;
}
template <class S> V3<S> cvec(const Eigen::Vector3d& v) { return {S(v.x()), S(v.y()), S(v.z())}; }
}  // namespace rnea_detail

// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) for the whole chain (all n joints; q, dq, ddq indexable by i).
// V is any container of S with operator[] and a size n (std::vector<S>, casadi's SX entries).
template <class S, class V>
std::vector<S> chain_rnea(const ChainRneaData& d, const V& q, const V& dq, const V& ddq) {
  using namespace rnea_detail;
  using std::cos;
  using std::sin;
  const int n = d.n();
  std::vector<M3<S>> R(n);
  std::vector<V3<S>> w(n), dw(n), dv(n), F(n), N(n);
  V3<S> w0{S(0), S(0), S(0)}, dw0 = w0, dv0 = cvec<S>(-d.gravity);
  for (int i = 0; i < n; ++i) {
    // Rotation parent -> frame i: R_P · Rz(q_i).
    const S c = cos(q[i]), s = sin(q[i]);
    const Eigen::Matrix3d& P = d.R[i];
    for (int r = 0; r < 3; ++r) {
      R[i][r][0] = P(r, 0) * c + P(r, 1) * s;
      R[i][r][1] = -P(r, 0) * s + P(r, 1) * c;
      R[i][r][2] = S(P(r, 2));
    }
    const V3<S>& wp = i ? w[i - 1] : w0;
    const V3<S>& dwp = i ? dw[i - 1] : dw0;
    const V3<S>& dvp = i ? dv[i - 1] : dv0;
    const V3<S> pz = cvec<S>(d.p[i]);
    const V3<S> wl = tmul(R[i], wp);
    w[i] = {wl[0], wl[1], wl[2] + dq[i]};
    const V3<S> dwl = tmul(R[i], dwp);
    const V3<S> wz = cross(wl, V3<S>{S(0), S(0), dq[i]});
    dw[i] = {dwl[0] + wz[0], dwl[1] + wz[1], dwl[2] + wz[2] + ddq[i]};
    dv[i] = tmul(R[i], add(dvp, add(cross(dwp, pz), cross(wp, cross(wp, pz)))));
    const V3<S> c_i = cvec<S>(d.com[i]);
    const V3<S> dvc = add(dv[i], add(cross(dw[i], c_i), cross(w[i], cross(w[i], c_i))));
    F[i] = {d.mass[i] * dvc[0], d.mass[i] * dvc[1], d.mass[i] * dvc[2]};
    N[i] = add(cmul<S>(d.inertia[i], dw[i]), cross(w[i], cmul<S>(d.inertia[i], w[i])));
  }
  std::vector<S> tau(n);
  V3<S> f{S(0), S(0), S(0)}, nn = f;  // force/moment of child i+1 on link i, in frame i
  for (int i = n - 1; i >= 0; --i) {
    V3<S> fi = add(F[i], f);
    V3<S> ni = add(N[i], add(nn, cross(cvec<S>(d.com[i]), F[i])));
    if (i + 1 < n) ni = add(ni, cross(cvec<S>(d.p[i + 1]), f));
    tau[i] = ni[2];
    // Into the parent frame (i − 1): rotate by R_i.
    f = mul(R[i], fi);
    nn = mul(R[i], ni);
  }
  return tau;
}

}  // namespace freeswing
