// Bounds of the distance between the first and the last axis of a 6-joint chain
// (ik/chain_reach.hpp): a branch and bound over the four middle joints.
#include "ik/chain_reach.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

#include "ik/ik_internal.hpp"

namespace freeswing {

namespace {

struct Box {
  double c[3], h[3];
  double bound;  // an upper (max search) or lower (min search) bound of |g| over the box
};

// w(v) = (A2·Rz(v1)·A3·Rz(v2)·A4·Rz(v3)·A5)·0 (the wrist point in the frame of joint 2) and
// its partial derivatives ∂w/∂v_i = z_i × (w − o_i).
struct Eval {
  Eigen::Vector3d w, J[3];
};

Eval evaluate(const ReducedChain& c, const double* v) {
  Eval e;
  Eigen::Vector3d z[3], o[3];
  Frame F = c.A[2];
  for (int i = 0; i < 3; ++i) {
    z[i] = F.R.col(2);
    o[i] = F.p;
    ik::mul_rz(F, v[i]);
    F.p.noalias() += F.R * c.A[i + 3].p;
    F.R = F.R * c.A[i + 3].R;
  }
  e.w = F.p;
  for (int i = 0; i < 3; ++i) e.J[i] = z[i].cross(e.w - o[i]);
  return e;
}

}  // namespace

WristDistanceBounds wrist_distance_bounds(const ReducedChain& c, double tol) {
  WristDistanceBounds b;
  b.o1 = c.A[0].p;
  b.w_tip = -(c.A[6].R.transpose() * c.A[6].p);
  // g = A1.p + A1.R·Rz(v0)·w with w in the frame of joint 2, so with a = A1.Rᵀ·A1.p
  // |g|² = |a|² + |w|² + 2·(a_z·w_z + a_xy·(Rz(v0)·w)_xy): over every v0, |g| lies between
  // fmin(w) = |(|w_xy| − |a_xy|, w_z + a_z)| and fmax(w) = |(|w_xy| + |a_xy|, w_z + a_z)|.
  // Both are 1-Lipschitz in w and fmax is convex; joint v0 is eliminated, the branch and bound
  // runs over v1..v3.
  const Eigen::Vector3d a = c.A[1].R.transpose() * c.A[1].p;
  const double axy = a.head<2>().norm();
  auto fmax = [&](const Eigen::Vector3d& w) { return std::hypot(w.head<2>().norm() + axy, w.z() + a.z()); };
  auto fmin = [&](const Eigen::Vector3d& w) { return std::hypot(w.head<2>().norm() - axy, w.z() + a.z()); };
  // L[i] bounds |w − o_i| (the links after joint v_i): |∂w/∂v_i| ≤ L[i] and
  // |∂²w/∂v_i∂v_j| ≤ L[max(i, j)], so |w(c + δ) − w(c) − J·δ| ≤ ½·Σ L[max(i,j)]·|δ_i|·|δ_j|.
  double L[3];
  double scale = 0;
  for (int k = 1; k <= 5; ++k) scale += c.A[k].p.norm();
  for (int i = 0; i < 3; ++i) {
    L[i] = 0;
    for (int k = i + 3; k <= 5; ++k) L[i] += c.A[k].p.norm();
  }
  Box root;
  for (int i = 0; i < 3; ++i) {
    const double lo = c.lower[i + 2], hi = c.upper[i + 2];
    const bool turn = !(hi - lo < 2 * M_PI);
    root.c[i] = turn ? 0.0 : 0.5 * (lo + hi);
    root.h[i] = turn ? M_PI : 0.5 * (hi - lo);
  }
  auto remainder = [&](const Box& x) {
    double r = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r += L[std::max(i, j)] * x.h[i] * x.h[j];
    return 0.5 * r;
  };
  auto upper = [&](const Box& x, const Eval& e) {  // fmax convex: its max at a vertex
    double m = 0;
    for (int s = 0; s < 8; ++s) {
      Eigen::Vector3d y = e.w;
      for (int i = 0; i < 3; ++i) y += ((s >> i) & 1 ? x.h[i] : -x.h[i]) * e.J[i];
      m = std::max(m, fmax(y));
    }
    return m + remainder(x);
  };
  auto lower = [&](const Box& x, const Eval& e) {
    double d = fmin(e.w) - remainder(x);
    for (int i = 0; i < 3; ++i) d -= x.h[i] * e.J[i].norm();
    return std::max(0.0, d);
  };
  const int kMaxBoxes = 100000;
  // One search per extremum: sign = +1 the maximum, −1 the minimum.
  auto search = [&](int sign) {
    auto value = [&](const Eval& e) { return sign > 0 ? fmax(e.w) : fmin(e.w); };
    auto worse = [&](const Box& p, const Box& x) { return sign * p.bound < sign * x.bound; };
    std::priority_queue<Box, std::vector<Box>, decltype(worse)> heap(worse);
    Eval e = evaluate(c, root.c);
    double best = value(e);
    root.bound = sign > 0 ? upper(root, e) : lower(root, e);
    heap.push(root);
    int evaluated = 0;
    while (!heap.empty() && evaluated < kMaxBoxes) {
      const Box x = heap.top();
      if (sign * (x.bound - best) <= tol) break;  // no box can beat the best by more than tol
      heap.pop();
      int k = 0;
      for (int i = 1; i < 3; ++i)
        if ((L[i] + 1e-9) * x.h[i] > (L[k] + 1e-9) * x.h[k]) k = i;
      for (int side = -1; side <= 1; side += 2) {
        Box y = x;
        y.h[k] = 0.5 * x.h[k];
        y.c[k] = x.c[k] + side * y.h[k];
        e = evaluate(c, y.c);
        ++evaluated, ++b.boxes;
        const double f = value(e);
        best = sign > 0 ? std::max(best, f) : std::min(best, f);
        y.bound = sign > 0 ? upper(y, e) : lower(y, e);
        if (sign * (y.bound - best) > tol) heap.push(y);
      }
    }
    // Every point of the domain lies in a box still in the heap or in one pruned because its
    // bound was within tol of the best value found.
    double r = best + sign * tol;
    if (!heap.empty()) r = sign > 0 ? std::max(r, heap.top().bound) : std::min(r, heap.top().bound);
    return r;
  };
  const double margin = 1e-6 * (1 + scale);
  b.hi = search(+1) + margin;
  b.lo = std::max(0.0, search(-1) - margin);
  return b;
}

}  // namespace freeswing
