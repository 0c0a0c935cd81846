// Numerical all-solutions method for a 6-chain with a consecutive parallel pair: sweep an end
// joint s over one turn; at each sample the other five joints solve the closed-form subproblem
// (Split, k = 2) exactly except for one signed residual r(s) per branch (≤ 4 branches). Branches
// are followed from sample to sample by nearest neighbour; a sign change of r brackets a
// solution, seeded by linear interpolation and Newton-polished on the full 6×6. Branch ends
// (where two quartic roots merge) are seeded too, so solutions between a last sample and a fold
// are not lost.
#include <cmath>

#include "freeswing/parallel.hpp"
#include "ik_internal.hpp"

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
  auto seed = [&](const double* u0) {
    Vec6 u;
    for (int i = 0; i < 6; ++i) u[i] = u0[i];
    if (newton_polish(c, target, u.data(), tol)) raw.push_back(u);
  };
  const double kMatch = 0.6;  // rad: farther than this, two samples are not the same branch
  for (int j = 0; j < N; ++j) {
    const int jn = (j + 1) % N;
    const double* A = &sc.cand[static_cast<size_t>(j) * 4 * kStride];
    const double* B = &sc.cand[static_cast<size_t>(jn) * 4 * kStride];
    const int na = sc.count[j], nb = sc.count[jn];
    bool b_matched[4] = {false, false, false, false};
    for (int a = 0; a < na; ++a) {
      const double* ua = A + a * kStride;
      int best = -1;
      double bd = kMatch;
      for (int b = 0; b < nb; ++b) {
        const double d = cdist(ua, B + b * kStride);
        if (d < bd) { bd = d; best = b; }
      }
      if (best < 0) { seed(ua); continue; }  // branch ends after sample j
      b_matched[best] = true;
      const double* ub = B + best * kStride;
      const double ra = ua[6], rb = ub[6];
      if ((ra < 0) != (rb < 0) || ra == 0) {
        const double t = ra == rb ? 0.0 : ra / (ra - rb);
        double u[6];
        for (int i = 0; i < 6; ++i) u[i] = ua[i] + t * wrap_pi(ub[i] - ua[i]);
        seed(u);
      }
    }
    for (int b = 0; b < nb; ++b)
      if (!b_matched[b]) {
        // branch starts at sample jn unless some other candidate at j is close to it
        bool near = false;
        for (int a = 0; a < na && !near; ++a) near = cdist(A + a * kStride, B + b * kStride) < kMatch;
        if (!near) seed(B + b * kStride);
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
