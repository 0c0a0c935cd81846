#include "freeswing/lock_angle/lock_angle_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/arm_scale.hpp"
#include "freeswing/core/caps.hpp"
#include "freeswing/core/motion_profile.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/ik/ik.hpp"
#include "freeswing/core/sampling.hpp"
#include "freeswing/lock_angle/workspace_occupancy.hpp"

namespace freeswing {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}


void mean_std(const std::vector<double>& v, double& mean, double& sd) {
  mean = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  sd = 0;
  if (v.size() > 1) {
    for (double x : v) sd += (x - mean) * (x - mean);
    sd = std::sqrt(sd / (v.size() - 1));
  }
}

// The default sweep (see LockAngleOptions) or the given range, which must lie within the limits.
void sweep_range(const Joint& J, const LockAngleOptions& opt, double& lo, double& hi) {
  if (opt.has_range) {
    require(opt.range_lo <= opt.range_hi, "range_deg: lower must be below upper");
    require(within_limits(J, opt.range_lo) && within_limits(J, opt.range_hi),
            "range_deg: outside the limits of the failed joint " + J.name);
    lo = clamp_to_limits(J, opt.range_lo), hi = clamp_to_limits(J, opt.range_hi);
    return;
  }
  lo = J.lower, hi = J.upper;
  if (hi - lo > 2 * M_PI) {  // one turn is every configuration
    if (lo <= -M_PI && hi >= M_PI) lo = -M_PI, hi = M_PI;
    else hi = lo + 2 * M_PI;
  }
}

// The sweep: anchor + k·step within [lo, hi] (a grid angle within kLimitTolerance outside a bound
// counts, clamped onto it), in radians and as the grid's own values in degrees,
// round(anchor_deg + k·step_deg, 10), which every output prints. The anchor is 0 for the joint's
// limits (the multiples of the step: integers for an integral step) and the range's lower end for
// a given range. A range that holds no grid angle is swept at lo alone.
void sweep_grid(double lo, double hi, double step, double anchor, std::vector<double>& rad,
                std::vector<double>& deg) {
  auto round10 = [](double x) { return std::round(x * 1e10) / 1e10; };
  double step_deg = round10(rad_to_deg(step));
  if (std::abs(step_deg - std::round(step_deg)) < 1e-9) step_deg = std::round(step_deg);
  const double anchor_deg = round10(rad_to_deg(anchor));
  const double tol = kLimitTolerance / step;
  const double k_lo = std::ceil((lo - anchor) / step - tol), k_hi = std::floor((hi - anchor) / step + tol);
  caps::check_count(std::max(1.0, k_hi - k_lo + 1), caps::kLockAngles, "step_deg", "the swept angles");
  rad.clear(), deg.clear();
  for (double k = k_lo; k <= k_hi; ++k) {
    const double d = round10(anchor_deg + k * step_deg);
    deg.push_back(d == 0 ? 0.0 : d);  // no -0
    rad.push_back(std::clamp(deg_to_rad(d), lo, hi));
  }
  if (rad.empty()) rad.push_back(lo), deg.push_back(round10(rad_to_deg(lo)));
}

// Set B (Step 2) by the options' rule; records the thresholds that made it.
void select_set_b(const LockAngleOptions& opt, LockAngleResult& res) {
  const int M = static_cast<int>(res.set_a.size());
  res.threshold_rule = opt.threshold_rule;
  if (opt.threshold_rule == ThresholdRule::TopFraction) res.top_fraction = opt.top_fraction;
  if (opt.threshold_rule == ThresholdRule::Absolute || M == 0) {
    res.w_min = opt.w_min, res.kappa_max = opt.kappa_max, res.s_min = opt.s_min;
    for (auto& c : res.set_a)
      c.in_b = c.indices.manipulability > opt.w_min && c.indices.condition_number < opt.kappa_max &&
               c.indices.min_singular_value > opt.s_min;
    return;
  }
  if (opt.threshold_rule == ThresholdRule::Relative) {
    // Each index within the margin of set A's best (docs/lock_angle.md "The choice").
    double w = -INFINITY, k = INFINITY, s = -INFINITY;
    for (const auto& c : res.set_a) {
      w = std::max(w, c.indices.manipulability);
      k = std::min(k, c.indices.condition_number);
      s = std::max(s, c.indices.min_singular_value);
    }
    const double f = 1.0 - opt.relative_margin;
    res.relative_margin = opt.relative_margin;
    res.w_min = f * w, res.kappa_max = k / f, res.s_min = f * s;
    int kept = 0;
    for (auto& c : res.set_a)
      kept += c.in_b = c.indices.manipulability >= res.w_min && c.indices.condition_number <= res.kappa_max &&
                       c.indices.min_singular_value >= res.s_min;
    if (kept > 0) return;
    // No member is within the margin on all three at once (the bests are far apart): rank set A
    // instead, which always keeps some.
    LockAngleOptions ranked = opt;
    ranked.threshold_rule = ThresholdRule::TopFraction;
    select_set_b(ranked, res);
    return;
  }
  // Percentile of each member within A for each index (the fraction of A it is at least as good
  // as; ties share one value), its score the worst of the three.
  std::vector<double> score(M, 1.0);
  auto rank = [&](auto key) {  // key: larger is better
    std::vector<int> o(M);
    for (int i = 0; i < M; ++i) o[i] = i;
    std::sort(o.begin(), o.end(), [&](int a, int b) { return key(res.set_a[a].indices) < key(res.set_a[b].indices); });
    for (int i = 0; i < M;) {
      int j = i;
      while (j + 1 < M && !(key(res.set_a[o[i]].indices) < key(res.set_a[o[j + 1]].indices))) ++j;
      for (int t = i; t <= j; ++t) score[o[t]] = std::min(score[o[t]], double(j + 1) / M);
      i = j + 1;
    }
  };
  rank([](const DegradedIndices& d) { return d.manipulability; });
  rank([](const DegradedIndices& d) { return -d.condition_number; });
  rank([](const DegradedIndices& d) { return d.min_singular_value; });
  std::vector<double> sorted = score;
  std::sort(sorted.begin(), sorted.end(), std::greater<double>());
  const int keep = std::max(1, static_cast<int>(std::ceil(opt.top_fraction * M - 1e-9)));
  const double cut = sorted[keep - 1];
  res.w_min = INFINITY, res.kappa_max = -INFINITY, res.s_min = INFINITY;
  for (int i = 0; i < M; ++i) {
    auto& c = res.set_a[i];
    c.in_b = score[i] >= cut;
    if (!c.in_b) continue;
    res.w_min = std::min(res.w_min, c.indices.manipulability);
    res.kappa_max = std::max(res.kappa_max, c.indices.condition_number);
    res.s_min = std::min(res.s_min, c.indices.min_singular_value);
  }
}

// Set A from the solved rows (grouped by angle, in sweep order): an angle whose pose is a
// self-motion continuum contributes one member, its family (docs/method.md §3 step 1): the
// sample nearest the configuration at failure with the failed joint at that angle (the joint
// motion of the tie-break, so the least motion along the family), the first that does not
// collide if any does not. Exact ties: the first in row order.
std::vector<LockConfiguration> family_members(const Robot& robot, int locked,
                                              const Eigen::VectorXd& q_failure,
                                              const std::vector<double>& angles,
                                              const IkBatch& batch,
                                              std::vector<LockConfiguration> solved) {
  std::vector<LockConfiguration> out;
  out.reserve(solved.size());
  const int rows = static_cast<int>(solved.size());
  for (int s = 0; s < rows;) {
    int e = s;
    while (e < rows && batch.index[e] == batch.index[s]) ++e;
    const std::int64_t k = batch.index[s];
    if (!batch.continuum[k]) {
      for (int t = s; t < e; ++t) out.push_back(std::move(solved[t]));
      s = e;
      continue;
    }
    Eigen::VectorXd from = q_failure;
    from(locked) = angles[k];
    int best = -1;
    double best_motion = INFINITY;
    for (int t = s; t < e; ++t) {
      const double m = joint_motion(robot, from, solved[t].q).norm();
      const bool better = best < 0 || (solved[best].collides && !solved[t].collides) ||
                          (solved[best].collides == solved[t].collides && m < best_motion);
      if (better) best = t, best_motion = m;
    }
    out.push_back(std::move(solved[best]));
    out.back().continuum = true;
    out.back().family_samples = e - s;
    s = e;
  }
  return out;
}

// The relative rule's second half: the configuration at failure's branch competes. At the
// swept angle nearest the joint's angle at failure and at every angle of set C, the non-colliding
// member of set A nearest the configuration at failure (joint motion, its failed joint at that
// angle) joins set B when each of its indices is within branch_margin of set A's best.
void add_branch(const Robot& robot, int locked, const Eigen::VectorXd& q_failure, double margin,
                LockAngleResult& res) {
  double w = -INFINITY, k = INFINITY, s = -INFINITY;
  for (const auto& c : res.set_a) {
    w = std::max(w, c.indices.manipulability);
    k = std::min(k, c.indices.condition_number);
    s = std::max(s, c.indices.min_singular_value);
  }
  const double f = 1.0 - margin;
  res.branch_margin = margin;
  std::vector<char> angle_in(res.angles.size(), 0);
  for (const auto& c : res.set_a)
    if (c.in_b) angle_in[c.angle_index] = 1;
  int own = 0;
  for (size_t i = 1; i < res.angles.size(); ++i)
    if (std::abs(res.angles[i] - q_failure(locked)) < std::abs(res.angles[own] - q_failure(locked))) own = int(i);
  angle_in[own] = 1;
  const int M = static_cast<int>(res.set_a.size());
  for (int a = 0; a < M;) {
    int e = a;
    while (e < M && res.set_a[e].angle_index == res.set_a[a].angle_index) ++e;
    const int ai = res.set_a[a].angle_index;
    if (angle_in[ai]) {
      Eigen::VectorXd from = q_failure;
      from(locked) = res.angles[ai];
      int near = -1;
      double best = INFINITY;
      for (int t = a; t < e; ++t) {
        if (res.set_a[t].collides) continue;
        const double m = joint_motion(robot, from, res.set_a[t].q).norm();
        if (m < best) best = m, near = t;
      }
      if (near >= 0 && !res.set_a[near].in_b) {
        const DegradedIndices& d = res.set_a[near].indices;
        if (d.manipulability >= f * w && d.condition_number <= k / f && d.min_singular_value >= f * s)
          res.set_a[near].in_b = true, ++res.branch_added;
      }
    }
    a = e;
  }
}

}  // namespace

bool in_reachable_bands(const std::vector<std::pair<double, double>>& bands, double angle) {
  if (bands.empty()) return true;
  for (const auto& [lo, hi] : bands)
    if (angle >= lo - kLimitTolerance && angle <= hi + kLimitTolerance) return true;
  return false;
}

double grid_deg(const LockAngleResult& res, double angle) {
  for (size_t i = 0; i < res.angles.size() && i < res.angles_deg.size(); ++i)
    if (res.angles[i] == angle) return res.angles_deg[i];
  return std::round(rad_to_deg(angle) * 1e10) / 1e10;
}

const char* to_string(ThresholdRule r) {
  return r == ThresholdRule::Absolute ? "absolute" : r == ThresholdRule::TopFraction ? "top_fraction" : "relative";
}

ChooseRule parse_choose_rule(const std::string& s) {
  if (s == "nearest") return ChooseRule::Nearest;
  if (s == "ikpi") return ChooseRule::Ikpi;
  throw InputError("choose: '" + s + "' is not one of: nearest, ikpi");
}

const char* to_string(ChooseRule r) { return r == ChooseRule::Nearest ? "nearest" : "ikpi"; }

bool choose_lock_angle(const Robot& robot, LockAngleResult& res, const Eigen::VectorXd& q_from,
                       const LockAngleOptions& opt, double lo, double hi, bool braked) {
  robot.check_q(q_from, "q_from");
  // Step 6: the best angle; ties within noise are decided by the rule (least joint motion, then
  // IKPI; or IKPI, then motion) among the Pareto set of the tied configurations.
  auto allowed = [&](const LockCandidate& C) { return C.angle >= lo - 1e-12 && C.angle <= hi + 1e-12; };
  int lead = -1;
  for (size_t c = 0; c < res.candidates.size(); ++c) {
    res.candidates[c].tied = false;
    res.candidates[c].best_ikpi = NAN;
    res.candidates[c].best_configuration = -1;
    if (allowed(res.candidates[c]) && (lead < 0 || res.candidates[c].volume > res.candidates[lead].volume))
      lead = static_cast<int>(c);
  }
  for (auto& m : res.set_a) m.ikpi = m.motion = m.time = NAN, m.pareto = false;
  res.best_configuration = res.other_rule_configuration = -1;
  res.pareto.clear();
  res.reachable_bands_given = !opt.reachable_bands.empty();
  res.chose_unreachable = false;
  if (lead < 0) {
    res.ok = false;
    res.best = -1;
    return false;
  }
  const double vmax = res.candidates[lead].volume;
  std::vector<int> tied;
  for (size_t c = 0; c < res.candidates.size(); ++c) {
    auto& C = res.candidates[c];
    if (!allowed(C)) continue;
    const double noise = opt.tie_sigma * std::max(C.volume_std, res.candidates[lead].volume_std);
    C.tied = C.volume >= vmax - noise;
    if (C.tied) tied.push_back(static_cast<int>(c));
  }
  // IKPI normalization from Monte Carlo samples at the tied angles (one range for all, so the
  // values compare across angles).
  const int n = robot.n(), locked = res.locked;
  IndexRangeAccumulator acc;
  for (int c : tied) {
    std::vector<double> lq(n, res.candidates[c].angle);
    const std::int64_t N = std::max<std::int64_t>(1000, opt.ikpi_samples / std::max<size_t>(1, tied.size()));
    std::vector<double> q(n);
    for (std::int64_t k = 0; k < N; ++k) {
      sample_configuration(robot, 1u << locked, lq.data(), opt.seed ^ 0x1C91ull, k, q.data());
      acc.add(degraded_indices(robot, q.data(), 1u << locked, opt.char_length));
    }
  }
  for (int c : tied)  // the B members themselves widen the ranges, so they stay within [0, 3]
    for (int s : res.candidates[c].configurations) acc.add(res.set_a[s].indices);
  res.ikpi_normalization = acc.normalization(KappaScale::Log);
  // Time to reach: the healthy-joint stage's synchronised rest-to-rest move over the motion.
  const MotionLimits L = opt.limits.n() == robot.n() ? opt.limits : motion_limits(robot);
  Eigen::VectorXd vmax_h(n - 1), amax_h(n - 1), zero = Eigen::VectorXd::Zero(n - 1), dh(n - 1);
  for (int i = 0, h = 0; i < n; ++i)
    if (i != locked) vmax_h(h) = L.velocity(i), amax_h(h) = L.acceleration(i), ++h;
  for (int c : tied)
    for (int s : res.candidates[c].configurations) {
      LockConfiguration& m = res.set_a[s];
      Eigen::VectorXd from = q_from;
      if (!braked) from(locked) = res.candidates[c].angle;
      m.ikpi = ikpi(m.indices, res.ikpi_normalization);
      const Eigen::VectorXd d = joint_motion(robot, from, m.q);
      m.motion = d.norm();
      for (int i = 0, h = 0; i < n; ++i)
        if (i != locked) dh(h++) = d(i);
      m.time = SyncedMove(zero, dh, vmax_h, amax_h).duration();
    }
  // The competitors: the B members of the tied angles; only the reachable ones when one ties.
  bool any_reachable = false;
  for (int c : tied) any_reachable |= res.candidates[c].reachable;
  std::vector<int> comp;  // set_a indices
  std::vector<int> comp_cand;
  for (int c : tied)
    if (res.candidates[c].reachable || !any_reachable)
      for (int s : res.candidates[c].configurations) comp.push_back(s), comp_cand.push_back(c);
  // Pareto set: not dominated on (volume ↑, IKPI ↑, motion ↓, time ↓) by another competitor.
  auto dominates = [&](size_t a, size_t b) {
    const LockConfiguration &A = res.set_a[comp[a]], &B = res.set_a[comp[b]];
    const double va = res.candidates[comp_cand[a]].volume, vb = res.candidates[comp_cand[b]].volume;
    const bool ge = va >= vb && A.ikpi >= B.ikpi && A.motion <= B.motion && A.time <= B.time;
    const bool gt = va > vb || A.ikpi > B.ikpi || A.motion < B.motion || A.time < B.time;
    return ge && gt;
  };
  std::vector<char> on_front(comp.size(), 1);
  for (size_t a = 0; a < comp.size(); ++a)
    for (size_t b = 0; b < comp.size() && on_front[a]; ++b)
      if (b != a && dominates(b, a)) on_front[a] = 0;
  // a better than b under a rule: the first key, then the second; exact ties by set order.
  constexpr double kMotionTie = 1e-9, kIkpiTie = 1e-12;
  auto better = [&](int a, int b, ChooseRule rule) {
    if (b < 0) return true;
    const LockConfiguration &A = res.set_a[a], &B = res.set_a[b];
    const bool motion_tie = std::abs(A.motion - B.motion) <= kMotionTie;
    const bool ikpi_tie = std::abs(A.ikpi - B.ikpi) <= kIkpiTie;
    if (rule == ChooseRule::Nearest) {
      if (!motion_tie) return A.motion < B.motion;
      return !ikpi_tie && A.ikpi > B.ikpi;
    }
    if (!ikpi_tie) return A.ikpi > B.ikpi;
    return !motion_tie && A.motion < B.motion;
  };
  const ChooseRule other = opt.choose == ChooseRule::Nearest ? ChooseRule::Ikpi : ChooseRule::Nearest;
  int best = -1;
  for (int c : tied) {  // each tied angle's own best, reachable or not
    auto& C = res.candidates[c];
    for (int s : C.configurations)
      if (better(s, C.best_configuration, opt.choose)) C.best_configuration = s;
    C.best_ikpi = res.set_a[C.best_configuration].ikpi;
  }
  for (size_t a = 0; a < comp.size(); ++a) {  // the winners: Pareto members only
    if (!on_front[a]) continue;
    const int s = comp[a];
    res.set_a[s].pareto = true;
    res.pareto.push_back(s);
    if (better(s, res.best_configuration, opt.choose)) res.best_configuration = s, best = comp_cand[a];
    if (better(s, res.other_rule_configuration, other)) res.other_rule_configuration = s;
  }
  std::sort(res.pareto.begin(), res.pareto.end());
  res.rule = opt.choose;
  res.from_braked = braked;
  res.motion_from = q_from;
  res.best = best;
  res.best_angle = res.candidates[best].angle;
  res.best_q = res.set_a[res.best_configuration].q;
  res.chose_unreachable = !res.candidates[best].reachable;
  res.ok = true;
  return true;
}

LockAngleResult lock_angle_study(const Robot& robot, int locked, const Frame& pose,
                                 const Eigen::VectorXd& q_failure, const LockAngleOptions& options) {
  const auto t_start = Clock::now();
  LockAngleOptions opt = options;  // its reachable_bands may be filled on demand below
  const int n = robot.n();
  require(locked >= 0 && locked < n, "failed_joint: out of range");
  check_pose(pose, "pose");
  robot.check_q(q_failure, "q_failure");
  require(std::isfinite(opt.step) && opt.step > 0, "step_deg: must be > 0");
  require(opt.samples >= 0, "samples: must be >= 1 (or 0 for the default)");
  require(opt.seeds >= 1, "seeds: must be >= 1");
  require(std::isfinite(opt.cell) && opt.cell >= 0, "cell: must be a positive length (m), or 0 for the default");
  if (opt.threshold_rule == ThresholdRule::Absolute) {
    require(!std::isnan(opt.w_min) && !std::isnan(opt.kappa_max) && !std::isnan(opt.s_min),
            "thresholds: must be numbers (not NaN)");
    require(opt.kappa_max >= 1, "thresholds: the condition number bound must be >= 1");
  } else if (opt.threshold_rule == ThresholdRule::TopFraction) {
    require(opt.top_fraction > 0 && opt.top_fraction <= 1, "top_fraction: must be in (0, 1]");
  } else {
    require(opt.relative_margin >= 0 && opt.relative_margin < 1, "margin: must be in [0, 1)");
  }
  for (const auto& [blo, bhi] : opt.reachable_bands)
    require(std::isfinite(blo) && std::isfinite(bhi) && blo <= bhi,
            "reachable_bands: each band must be [lo, hi] with finite lo <= hi (rad)");
  require(std::isfinite(opt.char_length) && opt.char_length >= 0,
          "characteristic_length: must be a finite length >= 0 (0 = no scaling)");
  caps::check_count(double(opt.samples), caps::kLockSamples, "samples", "the samples per angle and seed");
  caps::check_count(double(opt.seeds), caps::kLockSeeds, "seeds", "the seeds");
  caps::check_count(double(opt.samples) * opt.seeds, caps::kLockSampleWork, "samples", "samples x seeds");
  if (opt.converge) {
    require(opt.max_samples >= 1, "max_samples: must be >= 1");
    caps::check_count(double(opt.max_samples) * opt.seeds, caps::kLockSampleWork, "max_samples",
                      "max_samples x seeds");
  }
  const double cell = opt.cell > 0 ? opt.cell : default_cell(arm_reach(robot));
  auto progress = [&](const char* s, double f) {
    if (opt.progress) opt.progress(s, f);
  };

  LockAngleResult res;
  res.locked = locked;
  res.seeds = opt.seeds;
  const Joint& J = robot.joints()[locked];
  double lo, hi;
  sweep_range(J, opt, lo, hi);
  sweep_grid(lo, hi, opt.step, opt.has_range ? lo : 0.0, res.angles, res.angles_deg);
  const int count = static_cast<int>(res.angles.size());

  // Step 1: set A — every IK solution at every swept angle (batched, parallel).
  progress("inverse kinematics", 0.0);
  const auto t_ik = Clock::now();
  std::vector<Frame> poses(count, pose);
  IkBatch batch;
  ik_locked_batch(robot, locked, res.angles.data(), poses.data(), count, batch, opt.ik);
  res.time_ik = since(t_ik);
  progress("inverse kinematics", 1.0);
  const int rows = batch.size();
  std::vector<LockConfiguration> solved(rows);
  const CollisionWorld* world = opt.collision && opt.collision->active() ? opt.collision : nullptr;
#pragma omp parallel
  {
    std::optional<CollisionQuery> cq;
    if (world) cq.emplace(*world);
#pragma omp for schedule(static)
    for (int s = 0; s < rows; ++s) {
      LockConfiguration& c = solved[s];
      c.angle_index = static_cast<int>(batch.index[s]);
      c.q = Eigen::Map<const Eigen::VectorXd>(batch.q.data() + static_cast<size_t>(s) * n, n);
      c.indices = degraded_indices(robot, c.q.data(), 1u << locked, opt.char_length);
      c.collides = cq && cq->collides(c.q.data());
    }
  }
  res.set_a = family_members(robot, locked, q_failure, res.angles, batch, std::move(solved));
  res.set_a_samples = rows;
  for (const auto& c : res.set_a) res.set_a_families += c.continuum;
  const int M = static_cast<int>(res.set_a.size());
  select_set_b(opt, res);
  for (auto& c : res.set_a) {  // a colliding configuration cannot be the one the arm takes
    if (!c.collides) continue;
    ++res.set_a_colliding;
    if (c.in_b) ++res.set_b_colliding, c.in_b = false;
  }
  res.set_a_count = M;
  if (M > 0 && opt.threshold_rule == ThresholdRule::Relative && res.threshold_rule == ThresholdRule::Relative &&
      opt.branch_margin > 0)
    add_branch(robot, locked, q_failure, opt.branch_margin, res);
  if (M == 0) {
    res.message = "pose: the end-effector pose at failure is not reachable with the failed joint "
                  "locked at any swept angle (set A is empty)";
    res.time_total = since(t_start);
    return res;
  }
  for (int s = 0; s < M; ++s) {  // the best by each single index, for the empty-B message
    auto better = [&](int cur, auto key) { return cur < 0 || key(res.set_a[s].indices) > key(res.set_a[cur].indices); };
    if (better(res.best_by_w, [](const DegradedIndices& x) { return x.manipulability; })) res.best_by_w = s;
    if (better(res.best_by_kappa, [](const DegradedIndices& x) { return -x.condition_number; })) res.best_by_kappa = s;
    if (better(res.best_by_s, [](const DegradedIndices& x) { return x.min_singular_value; })) res.best_by_s = s;
  }

  // Steps 2–3: sets B and C. The bands on demand only now, when set B is not empty: a study that
  // ends with an empty set B does not pay for them.
  if (opt.reachable_bands_on_demand &&
      std::any_of(res.set_a.begin(), res.set_a.end(), [](const auto& m) { return m.in_b; })) {
    opt.reachable_bands = opt.reachable_bands_on_demand();
    for (const auto& [blo, bhi] : opt.reachable_bands)
      require(std::isfinite(blo) && std::isfinite(bhi) && blo <= bhi,
              "reachable_bands: each band must be [lo, hi] with finite lo <= hi (rad)");
  }
  for (int s = 0; s < M; ++s) {
    if (!res.set_a[s].in_b) continue;
    ++res.set_b_count;
    const int ai = res.set_a[s].angle_index;
    if (res.candidates.empty() || res.candidates.back().angle != res.angles[ai]) {
      LockCandidate c;
      c.angle = res.angles[ai];
      c.angle_deg = res.angles_deg[ai];
      c.reachable = in_reachable_bands(opt.reachable_bands, c.angle);
      res.candidates.push_back(c);
    }
    res.candidates.back().configurations.push_back(s);
  }
  res.set_c_count = static_cast<int>(res.candidates.size());
  if (res.candidates.empty()) {
    // Only the Absolute rule, or collisions, can leave B empty. Say which index fails and by how much.
    const DegradedIndices& bw = res.set_a[res.best_by_w].indices;
    const DegradedIndices& bk = res.set_a[res.best_by_kappa].indices;
    const DegradedIndices& bs = res.set_a[res.best_by_s].indices;
    std::ostringstream m;
    if (res.threshold_rule != ThresholdRule::Absolute) {
      // A rule relative to set A always keeps some members: here every one it kept collides.
      // Say what decided: the rule, the bounds it found, and the collisions.
      m.precision(4);
      m << "collisions: set B is empty: the ";
      if (res.threshold_rule == ThresholdRule::Relative)
        m << "relative rule (each index within " << res.relative_margin * 100 << " % of set A's best";
      else
        m << "top-fraction rule (the top " << res.top_fraction * 100 << " % of set A";
      m << ": w >= " << res.w_min << ", kappa <= " << res.kappa_max << ", s >= " << res.s_min << ") keeps "
        << res.set_b_colliding << " of the " << M << " configurations of set A, and every one collides (" << res.set_a_colliding
        << " of set A collide)";
      if (res.set_a_colliding < M)
        m << "; " << M - res.set_a_colliding << " members of set A are free but outside these bounds (a wider "
          << "lock_angle.thresholds margin or top_fraction admits them)";
      m << "; a colliding configuration cannot be the arm's (allow a pair with collision.allowed_pairs if the model "
           "is wrong, or sweep other angles with lock_angle.range_deg)";
      res.message = m.str();
      res.time_total = since(t_start);
      return res;
    }
    m << "thresholds: no configuration of set A (" << M << ") passes w > " << opt.w_min
      << ", kappa < " << opt.kappa_max << ", s > " << opt.s_min
      << " (set B is empty)";
    if (res.set_b_colliding > 0)
      m << "; " << res.set_b_colliding << " configurations pass but collide";
    m << "; best over set A: manipulability " << bw.manipulability
      << (bw.manipulability > opt.w_min ? " (passes)" : " (fails)") << ", condition number "
      << bk.condition_number << (bk.condition_number < opt.kappa_max ? " (passes)" : " (fails)")
      << ", min singular value " << bs.min_singular_value
      << (bs.min_singular_value > opt.s_min ? " (passes)" : " (fails)")
      << "; thresholds: {top_fraction: 0.1} ranks set A instead (docs/defaults.md)";
    res.message = m.str();
    res.time_total = since(t_start);
    return res;
  }

  // Steps 4–5: Monte Carlo volumes on one common grid, several seeds.
  const auto t_vol = Clock::now();
  std::vector<double> cand_angles;
  for (const auto& c : res.candidates) cand_angles.push_back(c.angle);
  res.grid = WorkspaceOccupancy::common_grid(robot, locked, cand_angles, cell, opt.seed);
  const std::int64_t samples = opt.samples > 0 ? opt.samples : default_lock_samples(res.grid.size());
  caps::check_count(double(samples) * opt.seeds, caps::kLockSampleWork, "samples",
                    "samples x seeds (default: 10 per 3 cells of the common grid)");
  std::vector<WorkspaceOccupancy> occ;
  occ.reserve(opt.seeds);
  const double cell3 = cell * cell * cell;
  for (int k = 0; k < opt.seeds; ++k) {
    occ.emplace_back(robot, locked, cand_angles, res.grid, opt.seed + 1000003ull * k,
                     opt.memory_cap_bytes / opt.seeds);
    occ.back().add_samples(samples);
    progress("workspace volumes", double(k + 1) / opt.seeds);
  }
  auto update_volumes = [&]() {
    for (size_t c = 0; c < res.candidates.size(); ++c) {
      auto& C = res.candidates[c];
      C.volumes.clear();
      for (auto& o : occ) C.volumes.push_back(o.occupied()[c] * cell3);
      mean_std(C.volumes, C.volume, C.volume_std);
    }
  };
  update_volumes();
  res.samples = samples;
  auto leader = [&]() {
    int b = 0;
    for (size_t c = 1; c < res.candidates.size(); ++c)
      if (res.candidates[c].volume > res.candidates[b].volume) b = static_cast<int>(c);
    return b;
  };
  res.convergence.push_back({res.samples, res.candidates[leader()].volume, res.candidates[leader()].angle});

  // Convergence: keep doubling every candidate's samples until the leading volume changes by
  // less than converge_tol (relative). One forward kinematics per sample serves all candidates
  // (WorkspaceOccupancy), so growing all of them costs little more than growing one.
  if (opt.converge) {
    double prev = res.candidates[leader()].volume;
    while (res.samples * 2 <= opt.max_samples) {
      for (auto& o : occ) o.add_samples(res.samples);
      res.samples *= 2;
      update_volumes();
      const int b = leader();
      res.convergence.push_back({res.samples, res.candidates[b].volume, res.candidates[b].angle});
      progress("convergence", std::log2(double(res.samples) / samples) /
                                  std::max(1.0, std::log2(double(opt.max_samples) / samples)));
      const double cur = res.candidates[b].volume;
      if (std::abs(cur - prev) <= opt.converge_tol * cur) break;
      prev = cur;
    }
  }
  res.time_volume = since(t_vol);

  choose_lock_angle(robot, res, q_failure, opt, -INFINITY, INFINITY);
  res.time_total = since(t_start);
  return res;
}


}  // namespace freeswing
