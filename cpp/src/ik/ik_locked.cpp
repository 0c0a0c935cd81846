// LockedIk: method selection from the chain's geometry, the closed-form driver, the final
// clean-up (polish, wrap into limits, deduplicate), and the single and batched entry points.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/SVD>

#include "freeswing/core/error.hpp"
#include "detail/ik_internal.hpp"

namespace freeswing {

using namespace ik;

const char* ik_method_name(IkMethod m) {
  switch (m) {
    case IkMethod::ClosedForm: return "three_parallel";
    case IkMethod::SphericalWrist: return "spherical_wrist";
    case IkMethod::Sweep: return "parallel_pair_sweep";
    case IkMethod::EndPairSweep: return "end_pair_sweep";
    case IkMethod::MultiStart: return "multistart";
    case IkMethod::General6R: return "general_6r";
    default: return "auto";
  }
}

bool ik_method_is_closed_form(IkMethod m) {
  return m == IkMethod::ClosedForm || m == IkMethod::SphericalWrist;
}

namespace {

// T⁻¹ = A6⁻¹·Rz(−u6)·…·Rz(−u1)·A0⁻¹: the reversed chain in canonical form, angles negated.
ReducedChain invert_chain(const ReducedChain& c) {
  ReducedChain r = c;
  for (int i = 0; i <= c.m; ++i) r.A[i] = inv(c.A[c.m - i]);
  for (int i = 0; i < c.m; ++i) {
    r.joint[i] = c.joint[c.m - 1 - i];
    r.lower[i] = -c.upper[c.m - 1 - i];
    r.upper[i] = -c.lower[c.m - 1 - i];
  }
  return r;
}

// A solution of the inverted chain as angles of the chain itself: reversed order, negated.
Vec6 mirrored(const Vec6& u) {
  Vec6 v;
  for (int i = 0; i < 6; ++i) v[i] = -u[5 - i];
  return v;
}

// True when the closed-form candidate with cosines and sines cs reproduces the pose within eps
// (m and rad), checked on the chain's core F = Rz(u1)·A1·…·A5·Rz(u6) against
// Q = A0⁻¹·T·A6⁻¹ (two frame products fewer than the whole chain, no rotation logarithm).
// A0 and A6 are rigid, so with d = ‖Q.R − F.R‖_F the whole chain's rotation error is
// θ = 2·asin(d/√8) and its position error is at most |Q.p − F.p| + d·|A6.p|: both bounded here.
bool exact_candidate(const ReducedChain& w, const Frame& Q, const double* cs, double eps) {
  Frame F;
  F.R << cs[0], -cs[1], 0, cs[1], cs[0], 0, 0, 0, 1;
  F.p.setZero();
  for (int i = 1; i < 6; ++i) {
    F.p.noalias() += F.R * w.A[i].p;
    F.R = F.R * w.A[i].R;
    mul_rz_cs(F, cs[2 * i], cs[2 * i + 1]);
  }
  const double d = (Q.R - F.R).norm();
  // asin(x) ≤ 1.0001·x for x ≤ 0.02: θ ≤ 1.0001·d/√2
  if (!(d <= 0.02 && 1.0001 * d * M_SQRT1_2 <= eps)) return false;
  return (Q.p - F.p).norm() + d * w.A[6].p.norm() <= eps;
}

}  // namespace

struct LockedIk::Impl {
  ReducedChain chain;  // solutions are in its joint order
  ReducedChain work;   // chain the solver runs on (chain or its inverse)
  bool inverted = false;
  IkOptions opt;
  IkMethod method = IkMethod::MultiStart;
  Split split;                // ClosedForm
  SphericalPlan sph;          // SphericalWrist
  struct EndPairForm {        // EndPairSweep: one or two formulations (chain and its inverse)
    ReducedChain work;
    bool inverted = false;
    EndPairPlan plan;
  };
  EndPairForm endpairs[2];
  int nendpair = 0;
  IkStatus status;            // of the last solve
  struct SweepForm {          // Sweep: one or two formulations (chain and its inverse)
    ReducedChain work;
    bool inverted = false;
    SweepPlan plan;
  };
  SweepForm sweeps[2];
  int nsweep = 0;
  std::vector<Vec6> raw2;
  Frame A0inv, A6inv;
  std::vector<Vec6> raw, uniq, cand;
  std::vector<Cs6> cand_cs;
  SweepScratch scratch;
  std::vector<int> order;
  std::vector<double> tmp;

  bool try_closed_form(bool inv) {
    const ReducedChain w = inv ? invert_chain(chain) : chain;
    // triple at free joints 1, 2, 3: one joint before, two after
    if (!axes_parallel(w, 1) || !axes_parallel(w, 2)) return false;
    Split s = make_split(3, w.A[1], w.A[2], w.A[3], w.A[4], w.A[5]);
    if (!s.ok) return false;
    work = w;
    inverted = inv;
    split = s;
    return true;
  }
  G6Plan g6;                  // General6R (also the fallback of the closed forms)
  G6Scratch g6s;
  bool g6_tried = false, g6_ok = false;
  bool general6r() {
    if (!g6_tried) {
      g6_tried = true;
      g6_ok = make_general6r(chain, g6);
    }
    return g6_ok;
  }
  // A pose the chosen method cannot solve (a degenerate pose of a closed form, or of the
  // elimination): the general solver, else the sweeps, else multistart; raw in chain order.
  void fallback(const Frame& pose_in) {
    raw.clear();
    status.complete = false;
    status.continuum = false;
    if (method != IkMethod::General6R && general6r()) {
      G6Status g;
      general6r_solve(g6, chain, pose_in, opt.tolerance, raw, g, g6s);
      if (!g.degenerate) {
        status.method = IkMethod::General6R;
        status.complete = g.complete;
        return;
      }
      raw.clear();
    }
    if (nsweep > 0 || nendpair > 0) {
      status.method = nsweep > 0 ? IkMethod::Sweep : IkMethod::EndPairSweep;
      run_secondary(pose_in);
      return;
    }
    status.method = IkMethod::MultiStart;
    multistart_solve(chain, pose_in, opt.multistart_seeds, opt.tolerance, raw);
  }
  // Appends (chain order) the raw solutions of the sweeps and of a snapped spherical wrist
  // planned next to the elimination: a second, independent source for the poses where the
  // elimination's certificate fails.
  void run_forms(const ReducedChain& w, bool inverted_form, const Frame& pose_in, int kind,
                 const void* plan) {
    raw2.clear();
    const Frame target = inverted_form ? inv(pose_in) : pose_in;
    if (kind == 0)
      sweep_solve(*static_cast<const SweepPlan*>(plan), w, target, opt.sweep_samples,
                  opt.tolerance, raw2, scratch);
    else if (kind == 1)
      endpair_solve(*static_cast<const EndPairPlan*>(plan), w, target, opt.sweep_samples,
                    opt.tolerance, raw2, scratch);
    else {
      SphericalStatus st;
      cand.clear();
      spherical_solve(*static_cast<const SphericalPlan*>(plan), target, opt.continuum_samples,
                      cand, st);
      for (Vec6 u : cand)
        if (newton_polish(w, target, u.data(), opt.tolerance, 30)) raw2.push_back(u);
    }
    for (const Vec6& u : raw2) raw.push_back(inverted_form ? mirrored(u) : u);
  }
  void run_secondary(const Frame& pose_in) {
    for (int f = 0; f < nsweep; ++f)
      run_forms(sweeps[f].work, sweeps[f].inverted, pose_in, 0, &sweeps[f].plan);
    for (int f = 0; f < nendpair; ++f)
      run_forms(endpairs[f].work, endpairs[f].inverted, pose_in, 1, &endpairs[f].plan);
    if (sph_secondary) run_forms(sph_work, sph_inverted, pose_in, 2, &sph);
  }
  // Near a singular pose two solutions approach each other across a fold (a near-double
  // root): the elimination may return one of the pair and the sweep's samples straddle both.
  // The pair splits along the Jacobian's null direction, so Newton is seeded from each
  // ill-conditioned solution a few steps along ±that direction (it converges to the twin, or
  // back, which the deduplication drops).
  void fold_twins(const Frame& pose_in) {
    const size_t n0 = raw.size();
    for (size_t r = 0; r < n0; ++r) {
      Eigen::Matrix<double, 6, 6> J;
      Frame F;
      chain_jacobian(chain, raw[r].data(), J, F);
      const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(J, Eigen::ComputeFullV);
      const auto sv = svd.singularValues();
      if (!(sv(5) < 1e-2 * sv(0))) continue;
      const Eigen::Matrix<double, 6, 1> v = svd.matrixV().col(5);
      for (double step : {0.002, 0.006, 0.02, 0.06, 0.2})
        for (int sg = -1; sg <= 1; sg += 2) {
          Vec6 u = raw[r];
          for (int i = 0; i < 6; ++i) u[i] += sg * step * v(i);
          if (newton_polish(chain, pose_in, u.data(), opt.tolerance, 30)) raw.push_back(u);
        }
    }
  }
  bool sph_secondary = false;  // a snapped spherical wrist kept next to the elimination
  ReducedChain sph_work;
  bool sph_inverted = false;

  bool try_spherical(bool inv) {
    const ReducedChain w = inv ? invert_chain(chain) : chain;
    SphericalPlan p;
    if (!make_spherical(w, p)) return false;
    work = w;
    inverted = inv;
    sph = p;
    return true;
  }
  bool try_endpair(bool inv) {
    EndPairForm f;
    f.work = inv ? invert_chain(chain) : chain;
    f.inverted = inv;
    if (nendpair >= opt.sweep_formulations || !make_endpair(f.work, f.plan)) return false;
    endpairs[nendpair++] = f;
    return true;
  }
  bool try_sweep(bool inv, bool first) {
    if (nsweep >= opt.sweep_formulations) return false;
    for (int i = 0; i < nsweep; ++i)
      if (sweeps[i].inverted == inv) return false;  // one formulation per direction
    SweepForm f;
    f.work = inv ? invert_chain(chain) : chain;
    f.inverted = inv;
    if (!make_sweep(f.work, first, f.plan)) return false;
    sweeps[nsweep++] = f;
    return true;
  }

  void init(const IkOptions& o) {
    opt = o;
    require(chain.m == 6, "robot: inverse kinematics needs 6 free joints (a 7-joint arm with one "
                          "joint locked, or a 6-joint arm); this chain has " +
                              std::to_string(chain.m));
    require(o.sweep_samples >= 8 && o.sweep_samples <= 100000,
            "options.sweep_samples: must be in 8..100000");
    require(o.sweep_formulations == 1 || o.sweep_formulations == 2,
            "options.sweep_formulations: must be 1 or 2");
    require(o.multistart_seeds >= 1 && o.multistart_seeds <= 1000000,
            "options.multistart_seeds: must be in 1..1000000");
    require(o.continuum_samples >= 2 && o.continuum_samples <= 100000,
            "options.continuum_samples: must be in 2..100000");
    require(std::isfinite(o.tolerance) && o.tolerance >= 1e-14 && o.tolerance <= 1e-3,
            "options.tolerance: must be in [1e-14, 1e-3]");
    const IkMethod want = o.method;
    bool done = false;
    if (want == IkMethod::Auto || want == IkMethod::ClosedForm ||
        want == IkMethod::SphericalWrist) {
      if (want != IkMethod::SphericalWrist) {
        done = try_closed_form(false) || try_closed_form(true);
        if (done) method = IkMethod::ClosedForm;
      }
      if (!done) {
        done = try_spherical(false) || try_spherical(true);
        if (done) method = IkMethod::SphericalWrist;
      }
      require(done || want == IkMethod::Auto,
              "options.method: no closed_form for this chain (it needs three consecutive "
              "parallel axes with one joint on one side and two on the other, or three axes "
              "through one point at either end)");
      // Axes that meet only within the snapping tolerance (URDFs rounding π/2): the general
      // solver is exact on the true chain, the snapped closed form is not (it loses
      // near-tangent pairs); where the elimination does not certify, the union of both.
      if (done && want == IkMethod::Auto && method == IkMethod::SphericalWrist && !sph.exact &&
          general6r()) {
        method = IkMethod::General6R;
        sph_secondary = true;
        sph_work = work;
        sph_inverted = inverted;
        work = chain;
        inverted = false;
      }
    }
    if (!done && (want == IkMethod::Auto || want == IkMethod::General6R)) {
      done = general6r();
      if (done) {
        method = IkMethod::General6R;
        work = chain;
        inverted = false;
        if (want == IkMethod::Auto) {  // the sweeps as the second source (run_secondary)
          try_sweep(false, true) || try_sweep(false, false);
          try_sweep(true, true) || try_sweep(true, false);
          if (nsweep == 0) {
            try_endpair(false);
            try_endpair(true);
          }
        }
      }
      require(done || want == IkMethod::Auto,
              "options.method: general_6r found no regular formulation of this chain (every "
              "choice of eliminated joints is degenerate for its geometry)");
    }
    if (!done && (want == IkMethod::Auto || want == IkMethod::Sweep)) {
      try_sweep(false, true) || try_sweep(false, false);
      try_sweep(true, true) || try_sweep(true, false);
      done = nsweep > 0;
      if (done) {
        method = IkMethod::Sweep;
        work = sweeps[0].work;
        inverted = sweeps[0].inverted;
      }
      require(done || want == IkMethod::Auto,
              "options.method: sweep needs a consecutive parallel axis pair with two joints "
              "on one side and two on the other (after the swept end joint)");
    }
    if (!done && (want == IkMethod::Auto || want == IkMethod::EndPairSweep)) {
      try_endpair(false);
      try_endpair(true);
      done = nendpair > 0;
      if (done) {
        method = IkMethod::EndPairSweep;
        work = endpairs[0].work;
        inverted = endpairs[0].inverted;
      }
      require(done || want == IkMethod::Auto,
              "options.method: end_pair_sweep needs the first or last two axes to meet");
    }
    if (!done) {
      work = chain;
      inverted = false;
      method = IkMethod::MultiStart;
    }
    A0inv = inv(work.A[0]);
    A6inv = inv(work.A[6]);
    raw.reserve(64);
    uniq.reserve(64);
    for (int i = 0; i < 6; ++i) by_pos[i] = i;
    std::sort(by_pos, by_pos + 6, [&](int a, int c) { return chain.joint[a] > chain.joint[c]; });
  }

  void solve_raw(const Frame& pose_in) {
    raw.clear();
    const Frame target = inverted ? inv(pose_in) : pose_in;
    const double tol = opt.tolerance;
    status.method = method;
    status.complete = ik_method_is_closed_form(method);
    status.continuum = false;
    if (method == IkMethod::General6R) {
      G6Status g;
      general6r_solve(g6, chain, pose_in, tol, raw, g, g6s);
      if (g.degenerate) {
        fallback(pose_in);
      } else {
        status.complete = g.complete;
        if (!g.complete) {  // the union: not proven, fewer misses
          run_secondary(pose_in);
          fold_twins(pose_in);
        }
      }
      return;
    }
    if (method == IkMethod::SphericalWrist) {
      SphericalStatus st;
      cand.clear();
      cand_cs.clear();
      spherical_solve(sph, target, opt.continuum_samples, cand, st, &cand_cs);
      // Verified from the cosines and sines the closed form holds (exact_candidate); Newton
      // only where the candidate is not exact to 1e-2·tolerance (or the geometry was snapped).
      const Frame Q = mul(mul(A0inv, target), A6inv);
      for (size_t r = 0; r < cand.size(); ++r) {
        Vec6 u = cand[r];
        if (exact_candidate(work, Q, cand_cs[r].data(), 1e-2 * tol) ||
            newton_polish(work, target, u.data(), tol, 30))
          raw.push_back(u);
      }
      status.continuum = st.continuum;
      status.complete = !st.degenerate && sph.exact;
    } else if (method == IkMethod::ClosedForm) {
      const Frame Q = mul(mul(A0inv, target), A6inv);
      double out[8][6], res[8], cs[8][12];
      const int nc = split_solve(split, Q, out, res, cs);
      if (nc < 0) {  // degenerate pose for the closed form: fall back
        fallback(pose_in);
        return;
      } else {
        for (int r = 0; r < nc; ++r) {
          Vec6 u;
          for (int i = 0; i < 6; ++i) u[i] = out[r][i];
          // Verified by FK from the cosines and sines the closed form already holds; Newton
          // only where the candidate is not exact to 1e-2·tolerance.
          if (exact_candidate(work, Q, cs[r], 1e-2 * tol) ||
              newton_polish(work, target, u.data(), tol, 10))
            raw.push_back(u);
        }
      }
    } else if (method == IkMethod::EndPairSweep) {
      // both ends where both pairs meet (the union: their degenerate samples differ)
      for (int f = 0; f < nendpair; ++f) run_forms(endpairs[f].work, endpairs[f].inverted, pose_in, 1, &endpairs[f].plan);
      return;
    } else if (method == IkMethod::Sweep) {
      for (int f = 0; f < nsweep; ++f) run_forms(sweeps[f].work, sweeps[f].inverted, pose_in, 0, &sweeps[f].plan);
      return;
    } else {
      multistart_solve(work, target, opt.multistart_seeds, tol, raw);
    }
    if (inverted)
      for (Vec6& u : raw) u = mirrored(u);
  }

  // Wrap, deduplicate, expand into the limits, append full n-vectors to q, sorted.
  // Each geometric solution's 2π copies are written as one run already in lexicographic order
  // (the last robot joint turning fastest, copies ascending); the runs are then merged, so the
  // ~100 rows of a ±270° arm are never sorted as a whole.
  int finish(std::vector<double>& q) {
    uniq.clear();
    for (Vec6 u : raw) {
      for (double& x : u) x = wrap_pi(x);
      bool dup = false;
      for (const Vec6& v : uniq) {
        double d = 0;
        for (int i = 0; i < 6 && d < 1e-7; ++i) d = std::max(d, std::abs(wrap_pi(u[i] - v[i])));
        if (d < 1e-7) { dup = true; break; }
      }
      if (!dup) uniq.push_back(u);
    }
    const int n = chain.n;
    const size_t first = q.size();
    run_end.clear();
    for (const Vec6& u : uniq) {
      double copies[6][4];
      int nc[6];
      bool ok = true;
      for (int i = 0; i < 6 && ok; ++i) {
        const double lo = chain.lower[i], hi = chain.upper[i];
        nc[i] = 0;
        // the lowest copy ≥ lo − 1e-12 (u is wrapped to [−π, π] and the limits are finite)
        const double z = (lo - 1e-12 - u[i]) * (0.5 / M_PI);
        long long kz = static_cast<long long>(z);  // ceil(z), inline (|z| is small)
        if (static_cast<double>(kz) < z) ++kz;
        double x = u[i] + 2 * M_PI * static_cast<double>(kz);
        for (; nc[i] < 4 && x <= hi + 1e-12; x += 2 * M_PI)
          copies[i][nc[i]++] = std::min(hi, std::max(lo, x));
        if (nc[i] == 0) ok = false;
        if (ok && !opt.all_turns && nc[i] > 1) {
          const double mid = 0.5 * (lo + hi);
          double best = copies[i][0];
          for (int c = 1; c < nc[i]; ++c)
            if (std::abs(copies[i][c] - mid) < std::abs(best - mid)) best = copies[i][c];
          copies[i][0] = best;
          nc[i] = 1;
        }
      }
      if (!ok) continue;
      size_t rows = 1;
      for (int i = 0; i < 6; ++i) rows *= nc[i];
      size_t base = q.size();
      q.resize(base + rows * n);
      int idx[6] = {0, 0, 0, 0, 0, 0};
      for (size_t r = 0; r < rows; ++r, base += n) {
        if (chain.locked >= 0) q[base + chain.locked] = chain.locked_angle;
        for (int i = 0; i < 6; ++i) q[base + chain.joint[i]] = copies[i][idx[i]];
        int k = 0;
        while (k < 6 && ++idx[by_pos[k]] == nc[by_pos[k]]) idx[by_pos[k++]] = 0;
        if (k == 6) break;
      }
      run_end.push_back(q.size());
    }
    const int count = static_cast<int>((q.size() - first) / n);
    const int runs = static_cast<int>(run_end.size());
    if (runs > 1 && count == runs) {  // one row per run (no extra turns): insertion sort
      double* b = q.data() + first;
      double row[kMaxJoints];
      for (int i = 1; i < count; ++i) {
        double* ri = b + static_cast<size_t>(i) * n;
        int k = i;
        while (k > 0 && std::lexicographical_compare(ri, ri + n, b + (k - 1) * n, b + k * n)) --k;
        if (k == i) continue;
        std::memcpy(row, ri, n * sizeof(double));
        std::memmove(b + static_cast<size_t>(k + 1) * n, b + static_cast<size_t>(k) * n,
                     static_cast<size_t>(i - k) * n * sizeof(double));
        std::memcpy(b + static_cast<size_t>(k) * n, row, n * sizeof(double));
      }
    } else if (runs > 1) {  // k-way merge of the sorted runs (rows are distinct: no ties)
      size_t head[kMaxRuns];
      const int R = std::min(runs, kMaxRuns);
      if (runs > kMaxRuns) {  // never for ≤ 16 solutions; sort as a whole to stay correct
        sort_rows(q.data() + first, count, n);
        return count;
      }
      for (int r = 0; r < R; ++r) head[r] = r == 0 ? first : run_end[r - 1];
      tmp.resize(q.size() - first);
      const double* b = q.data();
      for (size_t o = 0; o < tmp.size(); o += n) {
        int best = -1;
        for (int r = 0; r < R; ++r) {
          if (head[r] == run_end[r]) continue;
          if (best < 0 || std::lexicographical_compare(b + head[r], b + head[r] + n, b + head[best],
                                                       b + head[best] + n))
            best = r;
        }
        std::memcpy(tmp.data() + o, b + head[best], n * sizeof(double));
        head[best] += n;
      }
      std::memcpy(q.data() + first, tmp.data(), tmp.size() * sizeof(double));
    }
    return count;
  }
  static constexpr int kMaxRuns = 64;
  int by_pos[6] = {0, 1, 2, 3, 4, 5};  // free joints by robot position, last first (odometer)
  std::vector<size_t> run_end;
  void sort_rows(double* b, int count, int n) {
    order.resize(count);
    for (int i = 0; i < count; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](int a, int c) {
      return std::lexicographical_compare(b + a * n, b + a * n + n, b + c * n, b + c * n + n);
    });
    tmp.assign(b, b + static_cast<size_t>(count) * n);
    for (int i = 0; i < count; ++i)
      std::memcpy(b + static_cast<size_t>(i) * n, tmp.data() + static_cast<size_t>(order[i]) * n,
                  n * sizeof(double));
  }
};

LockedIk::LockedIk(const Robot& robot, int locked, double angle, const IkOptions& opt)
    : impl_(new Impl) {
  try {
    require(locked >= 0 && locked < robot.n(),
            "failed_joint: joint index out of range 1.." + std::to_string(robot.n()));
    const Joint& j = robot.joints()[locked];
    require(std::isfinite(angle), "locked_angle: must be finite");
    require(within_limits(j, angle),
            "locked_angle: " + std::to_string(angle) + " rad is outside the limits of " + j.name +
                " [" + std::to_string(j.lower) + ", " + std::to_string(j.upper) + "]");
    impl_->chain = reduce_chain(robot, locked, angle);
    impl_->init(opt);
  } catch (...) {
    delete impl_;
    throw;
  }
}

LockedIk::LockedIk(const ReducedChain& chain, const IkOptions& opt) : impl_(new Impl) {
  try {
    impl_->chain = chain;
    impl_->init(opt);
  } catch (...) {
    delete impl_;
    throw;
  }
}

LockedIk::~LockedIk() { delete impl_; }
LockedIk::LockedIk(LockedIk&& o) noexcept : impl_(o.impl_) { o.impl_ = nullptr; }

IkMethod LockedIk::method() const { return impl_->method; }
IkStatus LockedIk::status() const { return impl_->status; }
const ReducedChain& LockedIk::chain() const { return impl_->chain; }

int LockedIk::solve_append(const Frame& pose, std::vector<double>& q) {
  impl_->solve_raw(pose);
  return impl_->finish(q);
}

int LockedIk::solve(const Frame& pose, IkSolutions& out) {
  check_pose(pose, "pose");
  out.n = impl_->chain.n;
  out.q.clear();
  const int k = solve_append(pose, out.q);
  out.method = impl_->status.method;
  out.complete = impl_->status.complete;
  out.continuum = impl_->status.continuum;
  return k;
}

void check_pose(const Frame& pose, const std::string& argname) {
  // Messages are built only on failure: this runs once per solve.
  if (!(pose.R.allFinite() && pose.p.allFinite()))
    throw InputError(argname + ": contains NaN or Inf");
  const double e = (pose.R.transpose() * pose.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(e < 1e-6 && pose.R.determinant() > 0))
    throw InputError(argname + ": the rotation part is not orthonormal with determinant +1 (error " +
                     std::to_string(e) + ")");
}

int ik_locked(const Robot& robot, int locked, double angle, const Frame& pose, IkSolutions& out,
              const IkOptions& opt) {
  check_pose(pose, "pose");
  LockedIk plan(robot, locked, angle, opt);
  return plan.solve(pose, out);
}

}  // namespace freeswing
