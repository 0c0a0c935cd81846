// Numerical all-solutions method for a 6-chain with a consecutive parallel pair: sweep an end
// joint s over one turn; at each sample the other five joints solve the closed-form subproblem
// (Split, k = 2) exactly except for one signed residual r(s) per branch (≤ 4 branches). Branches
// are followed from sample to sample by nearest neighbour; a sign change of r brackets a
// solution, seeded by linear interpolation and Newton-polished on the full 6×6. Branch ends
// (where two quartic roots merge) are seeded too, so solutions between a last sample and a fold
// are not lost.
#include <cmath>

#include "freeswing/core/parallel.hpp"
#include "ik/ik_internal.hpp"

namespace freeswing::ik {

bool make_sweep(const ReducedChain& c, bool first, SweepPlan& plan) {
  if (c.m != 6) return false;
  plan.first = first;
  plan.A0inv = inv(c.A[0]);
  plan.A6inv = inv(c.A[6]);
  if (first) {
    if (!axes_parallel(c, 2)) return false;
    plan.split = make_split(2, c.A[2], c.A[3], Frame(), c.A[4], c.A[5]);
    plan.Ainv = inv(c.A[1]);
  } else {
    if (!axes_parallel(c, 1)) return false;
    plan.split = make_split(2, c.A[1], c.A[2], Frame(), c.A[3], c.A[4]);
    plan.Ainv = inv(c.A[5]);
  }
  return plan.split.ok;
}

namespace {
constexpr int kStride = 7;  // 6 angles + residual
inline double cdist(const double* a, const double* b) {
  double d = 0;
  for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(wrap_pi(a[i] - b[i])));
  return d;
}
}  // namespace

void sweep_solve(const SweepPlan& plan, const ReducedChain& c, const Frame& target, int samples,
                 double tol, std::vector<Vec6>& raw, SweepScratch& sc) {
  const int N = std::max(8, samples);
  sc.cand.resize(static_cast<size_t>(N) * 4 * kStride);
  sc.count.assign(N, 0);
  const Frame L = mul(mul(plan.A0inv, target), plan.A6inv);
  double out[8][6], res[8];
  for (int j = 0; j < N; ++j) {
    const double s = -M_PI + 2 * M_PI * j / N;
    Frame Q;
    if (plan.first) {
      Q = mul(plan.Ainv, mul(rz(-s), L));
    } else {
      Q = L;
      mul_rz(Q, -s);
      Q = mul(Q, plan.Ainv);
    }
    const int nc = split_solve(plan.split, Q, out, res);
    double* dst = &sc.cand[static_cast<size_t>(j) * 4 * kStride];
    int k = 0;
    for (int r = 0; r < nc && k < 4; ++r, ++k) {
      double* o = dst + k * kStride;
      if (plan.first) {
        o[0] = s;
        for (int i = 0; i < 5; ++i) o[i + 1] = out[r][i];
      } else {
        for (int i = 0; i < 5; ++i) o[i] = out[r][i];
        o[5] = s;
      }
      o[6] = res[r];
    }
    sc.count[j] = k;
  }
  sweep_branches(c, target, N, tol, raw, sc);
}

void sweep_branches(const ReducedChain& c, const Frame& target, int N, double tol,
                    std::vector<Vec6>& raw, SweepScratch& sc) {
  auto seed = [&](const double* u0) {
    Vec6 u;
    for (int i = 0; i < 6; ++i) u[i] = u0[i];
    if (newton_polish(c, target, u.data(), tol, 80)) raw.push_back(u);
  };
  auto seed_between = [&](const double* ua, const double* ub, double t) {
    double u[6];
    for (int i = 0; i < 6; ++i) u[i] = ua[i] + t * wrap_pi(ub[i] - ua[i]);
    seed(u);
  };
  auto at = [&](int j, int a) { return &sc.cand[(static_cast<size_t>(j) * 4 + a) * kStride]; };
  // Follow branches: nxt = nearest candidate at the next sample (same branch if close enough).
  const double kMatch = 0.6;  // rad
  sc.next.assign(static_cast<size_t>(N) * 4, -1);
  sc.prev.assign(static_cast<size_t>(N) * 4, -1);
  for (int j = 0; j < N; ++j) {
    const int jn = (j + 1) % N;
    for (int a = 0; a < sc.count[j]; ++a) {
      int best = -1;
      double bd = kMatch;
      for (int b = 0; b < sc.count[jn]; ++b) {
        const double d = cdist(at(j, a), at(jn, b));
        if (d < bd) { bd = d; best = b; }
      }
      sc.next[j * 4 + a] = best;
      if (best >= 0) sc.prev[jn * 4 + best] = a;
    }
  }
  for (int j = 0; j < N; ++j) {
    const int jn = (j + 1) % N, jp = (j + N - 1) % N;
    for (int a = 0; a < sc.count[j]; ++a) {
      const double* ua = at(j, a);
      const int b = sc.next[j * 4 + a], p = sc.prev[j * 4 + a];
      if (b < 0 || p < 0) seed(ua);  // a branch end: a solution may lie before the fold
      if (b < 0) continue;
      const double* ub = at(jn, b);
      const double r1 = ua[6], r2 = ub[6];
      if ((r1 < 0) != (r2 < 0) || r1 == 0) {
        seed_between(ua, ub, r1 == r2 ? 0.0 : r1 / (r1 - r2));
        continue;
      }
      if (p < 0) continue;
      // |r| has a local minimum without a sign change: two close roots may hide in it. Fit a
      // parabola through the three samples and seed at its roots.
      const double* up = at(jp, p);
      const double r0 = up[6];
      if ((r0 < 0) != (r1 < 0) || std::abs(r1) > std::abs(r0) || std::abs(r1) > std::abs(r2))
        continue;
      const double A = 0.5 * (r0 + r2) - r1, B = 0.5 * (r2 - r0);
      const double disc = B * B - 4 * A * r1;
      if (A == 0 || disc < 0) continue;
      for (int sg = -1; sg <= 1; sg += 2) {
        const double t = (-B + sg * std::sqrt(disc)) / (2 * A);
        if (t >= 0 && t <= 1.5) seed_between(ua, ub, t);
        else if (t < 0 && t >= -1.5) seed_between(ua, up, -t);
      }
    }
  }
}

void multistart_solve(const ReducedChain& c, const Frame& target, int seeds, double tol,
                      std::vector<Vec6>& raw) {
  for (int k = 0; k < seeds; ++k) {
    SampleRng rng(0x5EED1Cull, static_cast<std::uint64_t>(k));
    Vec6 u;
    for (int i = 0; i < 6; ++i) u[i] = -M_PI + 2 * M_PI * rng.uniform();
    if (newton_polish(c, target, u.data(), tol, 60)) raw.push_back(u);
  }
}

}  // namespace freeswing::ik
