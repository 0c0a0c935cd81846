// LockedIk: method selection from the chain's geometry, the closed-form driver, the final
// clean-up (polish, wrap into limits, deduplicate), and the single and batched entry points.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/SVD>

#include "freeswing/core/error.hpp"
#include "ik/ik_internal.hpp"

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
  // Plain scalars (row-major R, p): Eigen's aliased 3×3 products here went through stack
  // temporaries (store-forwarding stalls in the hottest loop of the closed forms).
  double R[9] = {cs[0], -cs[1], 0, cs[1], cs[0], 0, 0, 0, 1}, p[3] = {0, 0, 0};
  for (int i = 1; i < 6; ++i) {
    const Eigen::Matrix3d& A = w.A[i].R;
    const Eigen::Vector3d& a = w.A[i].p;
    const double c = cs[2 * i], s = cs[2 * i + 1];
    // M = A.R·Rz(u_i): columns c·A0 + s·A1, −s·A0 + c·A1, A2
    double M[9];
    for (int r = 0; r < 3; ++r) {
      M[3 * r] = c * A(r, 0) + s * A(r, 1);
      M[3 * r + 1] = c * A(r, 1) - s * A(r, 0);
      M[3 * r + 2] = A(r, 2);
    }
    double N[9];
    for (int r = 0; r < 3; ++r) {
      p[r] += R[3 * r] * a.x() + R[3 * r + 1] * a.y() + R[3 * r + 2] * a.z();
      for (int k = 0; k < 3; ++k)
        N[3 * r + k] = R[3 * r] * M[k] + R[3 * r + 1] * M[3 + k] + R[3 * r + 2] * M[6 + k];
    }
    for (int k = 0; k < 9; ++k) R[k] = N[k];
  }
  double d2 = 0;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      const double e = Q.R(r, k) - R[3 * r + k];
      d2 += e * e;
    }
  const double d = std::sqrt(d2);
  // asin(x) ≤ 1.0001·x for x ≤ 0.02: θ ≤ 1.0001·d/√2
  if (!(d <= 0.02 && 1.0001 * d * M_SQRT1_2 <= eps)) return false;
  const double ex = Q.p.x() - p[0], ey = Q.p.y() - p[1], ez = Q.p.z() - p[2];
  return std::sqrt(ex * ex + ey * ey + ez * ez) + d * w.A[6].p.norm() <= eps;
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
  template <class Plan>
  struct Form {               // one formulation of a sweep: the chain or its inverse, and its plan
    ReducedChain work;
    bool inverted = false;
    Plan plan;
  };
  using EndPairForm = Form<EndPairPlan>;  // EndPairSweep: one or two formulations
  using SweepForm = Form<SweepPlan>;      // Sweep: one or two formulations
  EndPairForm endpairs[2];
  int nendpair = 0;
  IkStatus status;            // of the last solve
  SweepForm sweeps[2];
  int nsweep = 0;
  std::vector<Vec6> raw2;
  Frame A0inv, A6inv;
  std::vector<Vec6> raw, uniq, cand;
  std::vector<Cs6> cand_cs;
  SweepScratch scratch;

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
  // Every formulation of a kind this chain has, both directions.
  void try_sweeps() {
    try_sweep(false, true) || try_sweep(false, false);
    try_sweep(true, true) || try_sweep(true, false);
  }
  void try_endpairs() {
    try_endpair(false);
    try_endpair(true);
  }
  // The first of the n formulations found becomes the method; a method asked for by name that
  // found none is refused with `why`.
  template <class Form>
  bool adopt_first(IkMethod m, const Form* forms, int n, IkMethod want, const std::string& why) {
    const bool found = n > 0;
    if (found) {
      method = m;
      work = forms[0].work;
      inverted = forms[0].inverted;
    }
    require(found || want == IkMethod::Auto, why);
    return found;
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
          try_sweeps();
          if (nsweep == 0) try_endpairs();
        }
      }
      require(done || want == IkMethod::Auto,
              "options.method: general_6r found no regular formulation of this chain (every "
              "choice of eliminated joints is degenerate for its geometry)");
    }
    if (!done && (want == IkMethod::Auto || want == IkMethod::Sweep)) {
      try_sweeps();
      done = adopt_first(IkMethod::Sweep, sweeps, nsweep, want,
                         "options.method: sweep needs a consecutive parallel axis pair with two joints "
                         "on one side and two on the other (after the swept end joint)");
    }
    if (!done && (want == IkMethod::Auto || want == IkMethod::EndPairSweep)) {
      try_endpairs();
      done = adopt_first(IkMethod::EndPairSweep, endpairs, nendpair, want,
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
    std::sort(asc, asc + 6, [&](int a, int c) { return chain.joint[a] < chain.joint[c]; });
  }

  Frame last_pose;  // of the last solve_raw: the merge of near rows in finish() checks it
  void solve_raw(const Frame& pose_in) {
    raw.clear();
    last_pose = pose_in;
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

  // Two rows closer than 1e-7 rad in every joint are one solution. Near a singular pose a root
  // is located only to about tolerance / σ_min in joint space (1e-6 rad at σ_min ~ 1e-7), so the
  // several sources land on it 1e-7..1e-4 apart: such rows are one solution when the pose error
  // at their midpoint is within tolerance and no larger than ~that of the rows themselves (the
  // valley of one root). A fold pair of distinct roots, each met to ~1e-15, has a bump of pose
  // error between them (canadarm2 J4: 2.6e-5 rad apart). The row of smaller pose error stays.
  double pose_err(const Vec6& u) const {
    const Eigen::Matrix<double, 6, 1> e = pose_error(last_pose, chain_fk(chain, u.data()));
    return std::max(e.head<3>().norm(), e.tail<3>().norm());
  }
  // Wrap, deduplicate, expand into the limits, append full n-vectors to q, sorted (emit: the
  // ~100 rows of a ±270° arm are written in order, never sorted as a whole).
  int finish(std::vector<double>& q) {
    // Newton converges only linearly near a double root: a search's row can stop, accepted, up
    // to 1e-4 rad short of the root (pose error just below tolerance). Such rows are polished
    // on, so that they land on the root (and merge below). The closed forms' rows are exact.
    if (!ik_method_is_closed_form(status.method))
      for (Vec6& u : raw)
        if (pose_err(u) > 1e-2 * opt.tolerance) newton_polish(chain, last_pose, u.data(), opt.tolerance, 60);
    uniq.clear();
    for (Vec6 u : raw) {
      for (double& x : u)  // most angles come from atan2, already in [−π, π]
        if (!(std::abs(x) <= M_PI)) x = wrap_pi(x);
      bool dup = false;
      for (Vec6& v : uniq) {
        double d = 0;
        // u, v in [−π, π]: the distance mod 2π is min(|δ|, 2π − |δ|), no rounding needed
        for (int i = 0; i < 6 && d < 1e-4; ++i) {
          const double a = std::abs(u[i] - v[i]);
          d = std::max(d, std::min(a, 2 * M_PI - a));
        }
        if (d < 1e-7) { dup = true; break; }
        if (d < 1e-4) {
          Vec6 mid;
          for (int i = 0; i < 6; ++i) mid[i] = v[i] + 0.5 * wrap_pi(u[i] - v[i]);
          const double eu = pose_err(u), ev = pose_err(v), em = pose_err(mid);
          if (em <= opt.tolerance && em <= 4 * std::max(eu, ev) + 1e-14) {
            if (eu < ev) v = u;
            dup = true;
            break;
          }
        }
      }
      if (!dup) uniq.push_back(u);
    }
    // Each geometric solution's copies within the limits, per joint (≤ 4 per joint: limits
    // span < 8π), ascending.
    nrun = 0;
    copies.resize(uniq.size() * 24);
    ncopies.resize(uniq.size() * 6);
    size_t total = 0;
    for (const Vec6& u : uniq) {
      double* cp = copies.data() + nrun * 24;
      int* nc = ncopies.data() + nrun * 6;
      bool ok = true;
      for (int i = 0; i < 6 && ok; ++i) {
        const double lo = chain.lower[i], hi = chain.upper[i];
        if (!opt.all_turns) {
          // the copy nearest the middle of the range (the lower one of a tie): within the
          // limits if any copy is
          const double mid = 0.5 * (lo + hi);
          const double t = (mid - u[i]) * (0.5 / M_PI) - 0.5;
          long long k = static_cast<long long>(t);  // ceil(t), inline and branch-free
          k += static_cast<double>(k) < t;
          const double x = u[i] + 2 * M_PI * static_cast<double>(k);
          cp[4 * i] = std::min(hi, std::max(lo, x));
          nc[i] = 1;
          ok = x >= lo - 1e-12 && x <= hi + 1e-12;
          continue;
        }
        nc[i] = 0;
        // the lowest copy ≥ lo − 1e-12 (u is wrapped to [−π, π] and the limits are finite)
        const double z = (lo - 1e-12 - u[i]) * (0.5 / M_PI);
        long long kz = static_cast<long long>(z);  // ceil(z), inline and branch-free
        kz += static_cast<double>(kz) < z;
        double x = u[i] + 2 * M_PI * static_cast<double>(kz);
        for (; nc[i] < 4 && x <= hi + 1e-12; x += 2 * M_PI)
          cp[4 * i + nc[i]++] = std::min(hi, std::max(lo, x));
        ok = nc[i] > 0;
      }
      if (!ok) continue;
      size_t rows = 1;
      for (int i = 0; i < 6; ++i) rows *= nc[i];
      total += rows;
      ++nrun;
    }
    // The rows sorted lexicographically, written in order: joint by joint in robot order, the
    // copies of the runs still tied on the joints before are sorted, and each group of equal
    // values recurses on the next joint; a single run is its own odometer (already in order).
    // No row is ever compared with another as a whole.
    const int n = chain.n;
    const size_t first = q.size();
    q.resize(first + total * n);
    out_row = q.data() + first;
    if (chain.locked >= 0) row[chain.locked] = chain.locked_angle;
    entries.resize(static_cast<size_t>(nrun) * 25 + 8);  // the groups on one path: ≤ (1 + 6·4)·nrun
    for (int r = 0; r < nrun; ++r) entries[r] = RunEntry{0.0, r};
    emit(0, entries.data(), nrun, entries.data() + nrun);
    return static_cast<int>(total);
  }
  struct RunEntry {
    double v;
    int run;
  };
  std::vector<double> copies;   // per run: 6 joints × ≤ 4 copies
  std::vector<int> ncopies;     // per run: copies per joint
  std::vector<RunEntry> entries;
  int nrun = 0;
  double row[kMaxJoints];
  double* out_row = nullptr;
  int asc[6] = {0, 1, 2, 3, 4, 5};  // free joints by robot position, first first
  // Writes, in lexicographic order, the rows of the runs g[0..ng) (tied on the joints at robot
  // positions before `level`, whose values are in row); free is scratch for the deeper levels.
  void emit(int level, const RunEntry* g, int ng, RunEntry* free) {
    const int n = chain.n;
    if (ng == 1 || level == 6) {
      for (int k = 0; k < ng; ++k) {  // odometer over levels ≥ level, the last fastest
        const double* cp = copies.data() + g[k].run * 24;
        const int* nc = ncopies.data() + g[k].run * 6;
        int idx[6] = {0, 0, 0, 0, 0, 0};
        for (int l = level; l < 6; ++l) row[chain.joint[asc[l]]] = cp[4 * asc[l]];
        for (;;) {
          std::memcpy(out_row, row, n * sizeof(double));
          out_row += n;
          int l = 5;
          for (; l >= level; --l) {
            const int i = asc[l];
            if (++idx[i] < nc[i]) {
              row[chain.joint[i]] = cp[4 * i + idx[i]];
              break;
            }
            idx[i] = 0;
            row[chain.joint[i]] = cp[4 * i];
          }
          if (l < level) break;
        }
      }
      return;
    }
    const int i = asc[level];
    int ne = 0;
    for (int k = 0; k < ng; ++k) {
      const int r = g[k].run;
      const double* cp = copies.data() + r * 24 + 4 * i;
      const int nc = ncopies[r * 6 + i];
      for (int c = 0; c < nc; ++c) {  // insertion by value (stable): a handful of entries
        const RunEntry e{cp[c], r};
        int p = ne++;
        while (p > 0 && e.v < free[p - 1].v) {
          free[p] = free[p - 1];
          --p;
        }
        free[p] = e;
      }
    }
    for (int a = 0; a < ne;) {
      int b = a + 1;
      while (b < ne && !(free[a].v < free[b].v)) ++b;  // equal values: tied on this joint
      row[chain.joint[i]] = free[a].v;
      emit(level + 1, free + a, b - a, free + ne);
      a = b;
    }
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
