// 2. The underactuated adjustment of a treatment (stages.hpp): the passive joint brought to the
// study's lock angle through a healthy joint and braked. If no controller reaches the study's
// angle, the angle is chosen again among those it can reach (set C within the passive joint's
// reachable range) and tried once more; if every motion that reaches is refused by a judgement
// of the attempt (it collides, or its brake cannot hold the joint), again away from the refused
// angles; and once braked, from where the arm actually is.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "freeswing/core/units.hpp"
#include "freeswing/dynamics/controller.hpp"
#include "stages.hpp"

namespace freeswing::stages {

namespace {

// The judgements that refuse an attempt that reached (adjustment.cpp: judge_attempt), by the
// start of its message: a collision of either stage, or a brake that cannot hold the joint.
bool collision_judged(const ActiveAttempt& at) {
  return at.message.rfind("the passive-stage motion collides", 0) == 0 ||
         at.message.rfind("the healthy-joint stage collides", 0) == 0;
}
bool brake_judged(const ActiveAttempt& at) { return at.message.rfind("the brake of ", 0) == 0; }

// A motion refused by a judgement (collision or brake) in a round that did not decide (a round's
// own attempts are in its result): said in the decision, or in the message when none reaches.
struct Collided {
  double angle;
  ActiveAttempt at;
  std::string text;
};

class AdjustmentStage {
 public:
  AdjustmentStage(Run& run, const Arm& arm, const CollisionWorld& world, Dynamics& dyn, Study& study,
                  TreatmentResult& R)
      : s(run.s), sw(run.sw), robot(arm.robot), k(arm.k), world(world), model(dyn.model), ao(dyn.ao),
        po(dyn.ao.passive), bands(dyn.bands), lo(study.lo), cyclic(study.cyclic), cyclic_band(study.cyclic_band),
        rest_angle(study.rest_angle), allow_lo(study.allow_lo), allow_hi(study.allow_hi), R(R), RC(R.collision) {}
  bool run();

 private:
  bool attempt(double angle, AdjustmentResult& out, const AdjustmentOptions& opts);
  void judge_healthy_within_attempts();
  std::string unless_collides() const;
  bool rechoose(AngleIntervals reach, const AdjustmentOptions& opts, const std::string& who, double skip = NAN);
  bool restudy_within(double alo, double ahi, std::string& how);
  bool first_attempts();
  bool judged_refused() const;
  // The member of set C the study would choose next, away from the refused angles: the study's
  // result for it and the interval it was chosen within.
  struct NextAngle {
    LockAngleResult lock;
    double lo, hi;
  };
  std::optional<NextAngle> next_angle(const std::vector<double>& refused_angles) const;
  bool choose_away_from_collisions(std::vector<double>& refused_angles);
  void rechoose_from_braked();
  std::string listed(size_t from, size_t to) const;
  bool refused();
  bool not_settled();
  bool passive_motion_clear();

  const Scenario& s;
  Stopwatch& sw;
  const Robot& robot;
  const int k;
  const CollisionWorld& world;
  const ReducedModel& model;
  AdjustmentOptions& ao;
  const PassiveOptions& po;
  const std::vector<ActiveJointBand>& bands;
  LockAngleOptions& lo;
  const bool cyclic;
  const AngleIntervals& cyclic_band;
  const double rest_angle;
  double &allow_lo, &allow_hi;
  TreatmentResult& R;
  TreatmentResult::Collision& RC;

  std::vector<Collided> collided;  // each motion refused by a judgement, once
  size_t collided_last_round = 0;  // where the last failed round's entries begin
  std::optional<AdjustmentResult> first_collided;  // the first motion that reached but was refused by a judgement
  AdjustmentOptions paper;  // the paper's treatment: its neighbour, rest to rest
  bool wider = false;       // `active`/`brake` allow more than the paper's treatment
  std::string cap_note;     // the re-choices stopped by adjustment.rechoices with set C not exhausted
};

bool AdjustmentStage::attempt(double angle, AdjustmentResult& out, const AdjustmentOptions& opts) {
  out = AdjustmentResult{};
  out.bands = bands;
  if (run_passive_stage(robot, k, s.q_at_failure, s.dq_at_failure, angle, opts, out)) return true;
  collided_last_round = collided.size();
  for (const ActiveAttempt& at : out.attempts)
    if (collision_judged(at) || brake_judged(at)) {
      std::ostringstream m;
      m << at.controller << "/J" << at.active + 1;
      for (size_t j = 1; j < at.joints.size(); ++j) m << "+J" << at.joints[j] + 1;
      m << " at " << angle * kDegPerRad << " deg (" << at.message << ")";  // it names the judgement
      if (std::none_of(collided.begin(), collided.end(), [&](const Collided& c) { return c.text == m.str(); }))
        collided.push_back({angle, at, m.str()});
    }
  if (!first_collided && std::any_of(out.attempts.begin(), out.attempts.end(), [](const ActiveAttempt& at) {
        return collision_judged(at) || brake_judged(at);
      }))
    first_collided = out;
  // Reached by none: keep the closest attempt's result (if it ran) and say why. One that did
  // not settle ends the treatment; one that reached but collides lets the next options be tried.
  R.message = std::string("adjustment: ") + out.message;
  return out.passive.series.t.size() > 0 && !out.passive.settled;
}

// The healthy-joint stage is judged within the attempts (AdjustmentOptions::healthy_final):
// from an attempt's braked state, to the configuration the treatment would then choose for it
// (as the re-choice after the brake below: its angle if the choice stays there, else the
// braked angle's own best member), so that a motion whose way back collides is refused while
// other motions and angles can still be tried. So is the brake's holding torque, where one is given
// (judge_brake), with or without a collision world.
void AdjustmentStage::judge_healthy_within_attempts() {
  if (world.active() || R.limits.has_brake_torque(k))
    // It outlives this object (in dyn.ao): it holds what it reads, not `this`.
    ao.healthy_final = [&R = R, &robot = robot, &lo = lo, &allow_lo = allow_lo,
                        &allow_hi = allow_hi](const AdjustmentResult& r) -> Eigen::VectorXd {
      LockAngleResult L = R.lock;
      if (choose_lock_angle(robot, L, r.q_post_brake, lo, allow_lo, allow_hi, true) &&
          std::abs(L.best_angle - r.target) < 1e-12)
        return L.best_q;
      if (choose_lock_angle(robot, L, r.q_post_brake, lo, r.target, r.target, true)) return L.best_q;
      return {};
    };
}

// What the re-choice's note says of a failed attempt whose kept motion reached but collides.
std::string AdjustmentStage::unless_collides() const {
  const AdjustmentResult& a = R.adjustment;
  if (!a.passive_collision_checked || a.passive_collision.ok) return "";
  std::ostringstream m;
  m << " without a collision (" << a.passive.controller << " with ";
  if (a.passive.active_joints.size() > 1)
    for (size_t i = 0; i < a.passive.active_joints.size(); ++i) m << (i ? "+" : "") << "J" << a.passive.active_joints[i] + 1;
  else
    m << "J" << a.active + 1;
  m << " reaches it, but its motion collides at t = " << a.passive_collision.time << " s: " << a.passive_collision.pair
    << ")";
  return m.str();
}

// No member of set C is reachable: rank set A within the reachable range [alo, ahi] by the same
// rule (a relative rule finds the best there; absolute thresholds would only be failed again).
bool AdjustmentStage::restudy_within(double alo, double ahi, std::string& how) {
  LockAngleOptions within = lo;
  within.has_range = true, within.range_lo = alo, within.range_hi = ahi;
  LockAngleResult L2 = lock_angle_study(robot, k, R.pose_at_failure, s.q_at_failure, within);
  if (L2.ok) {
    R.lock = std::move(L2);
    how = "the study re-run over the reachable range, set B by the same rule";
    return true;
  }
  std::ostringstream m;
  m << "; over the reachable range [" << alo * kDegPerRad << ", " << ahi * kDegPerRad
    << "] deg the lock-angle study finds nothing either: " << L2.message;
  R.message += m.str();
  return false;
}

// Re-choose the lock angle within `reach` (the interval nearest the study's angle first) and
// try once more with `opts`.
// skip: an angle just tried with the same options; chosen again, it is not tried twice.
bool AdjustmentStage::rechoose(AngleIntervals reach, const AdjustmentOptions& opts, const std::string& who,
                               double skip) {
  if (reach.empty()) return false;
  const LockAngleResult lock_before = R.lock;
  const std::string note_before = R.lock_note;
  const double reach_lo_before = R.reach_lo, reach_hi_before = R.reach_hi;
  const double allow_lo_before = allow_lo, allow_hi_before = allow_hi;
  std::sort(reach.begin(), reach.end(), [&](const auto& x, const auto& y) {
    auto d = [&](const std::pair<double, double>& v) {
      return std::abs(std::clamp(R.unrestricted_best_angle, v.first, v.second) - R.unrestricted_best_angle);
    };
    return d(x) < d(y);
  });
  double rlo = reach.front().first, rhi = reach.front().second;
  const double margin = 0.5 * kRadPerDeg;
  const Joint& P = robot.joints()[k];
  double alo = 0, ahi = -1;
  bool rechosen = false;
  for (const auto& iv : reach) {
    rlo = iv.first, rhi = iv.second;
    alo = std::max(P.lower, rlo + margin), ahi = std::min(P.upper, rhi - margin);
    if (alo <= ahi && choose_lock_angle(robot, R.lock, s.q_at_failure, lo, alo, ahi)) {
      rechosen = true;
      break;
    }
  }
  if (!rechosen) {
    // None of set C in any band: the widest band for the study's re-run below.
    auto widest = *std::max_element(reach.begin(), reach.end(), [](const auto& x, const auto& y) {
      return x.second - x.first < y.second - y.first;
    });
    rlo = widest.first, rhi = widest.second;
    alo = std::max(P.lower, rlo + margin), ahi = std::min(P.upper, rhi - margin);
  }
  std::string how = "locked at the best reachable angle of set C";
  if (!rechosen && alo <= ahi && lo.threshold_rule != ThresholdRule::Absolute) rechosen = restudy_within(alo, ahi, how);
  if (!rechosen) return false;
  R.reach_lo = rlo, R.reach_hi = rhi;
  allow_lo = rlo + margin, allow_hi = rhi - margin;
  std::ostringstream m;
  m << "the study's best angle " << R.unrestricted_best_angle * kDegPerRad
    << " deg cannot be reached by " << who << " (the nearest band of reachable angles is ["
    << rlo * kDegPerRad << ", " << rhi * kDegPerRad << "] deg); " << how;
  if (R.lock.best_angle == skip) {  // the same attempt again: its refusal stands
    R.lock = lock_before, R.lock_note = note_before, R.reach_lo = reach_lo_before, R.reach_hi = reach_hi_before;
    allow_lo = allow_lo_before, allow_hi = allow_hi_before;
    return false;
  }
  R.lock_note = m.str();
  R.message.clear();
  return attempt(R.lock.best_angle, R.adjustment, opts);
}

// The order (docs/dynamics.md, "Any healthy joint as the active one"): the paper's neighbour
// rest to rest, at the study's angle and then re-chosen within its reachable range (the
// paper's treatment, unchanged wherever it reaches); then every active joint, controller and
// brake mode that `active`/`brake` allow, at the study's angle and within the union of the
// healthy joints' bands.
bool AdjustmentStage::first_attempts() {
  paper = ao;
  paper.active.kind = ActiveSpec::Kind::Joint;
  paper.active.joints = {model.active_joint()};
  paper.other_controllers = false;
  if (paper.passive.brake == "auto") paper.passive.brake = "settled";
  const LockAngleResult lock0 = R.lock;
  const std::string note0 = R.lock_note;
  const double reach_lo0 = R.reach_lo, reach_hi0 = R.reach_hi;
  const double tried0 = R.lock.best_angle;
  bool adjusted = attempt(tried0, R.adjustment, paper);
  if (!adjusted && find_controller(po.controller).spec.settling_scan && !passive_is_cyclic(model)) {
    PassiveOptions ps = paper.passive;
    ps.active_max_velocity = R.limits.velocity(model.active_joint());
    ps.active_max_acceleration = R.limits.acceleration(model.active_joint());
    adjusted = rechoose(reachable_band(model, ps, 49), paper, po.controller + " with " + R.active_joint + unless_collides(),
                        tried0);
  }
  if (adjusted && R.adjustment.passive.settled) R.adjustment.active_spec = ao.active.text();
  if (adjusted && R.adjustment.passive.settled && ao.active.kind == ActiveSpec::Kind::Auto) {
    R.adjustment.decision = R.adjustment.passive.controller + " with " + R.active_joint +
                            ": the paper's choice (the failed joint's neighbour, rest to rest) reaches the "
                            "target; it is tried first";
  }
  wider = ao.active.kind == ActiveSpec::Kind::Auto || ao.passive.brake == "auto" || ao.other_controllers;
  if (!adjusted && wider) {
    R.lock = lock0;
    R.lock_note = note0;
    R.reach_lo = reach_lo0, R.reach_hi = reach_hi0;
    allow_lo = -INFINITY, allow_hi = INFINITY;
    const double tried = R.lock.best_angle;
    adjusted = attempt(tried, R.adjustment, ao);
    if (!adjusted && (!cyclic || !cyclic_band.empty())) {
      const std::string why = R.message;
      adjusted = rechoose(band_union(bands), ao, "any controller with " + ao.active.text() + " active joints" + unless_collides(),
                          tried);
      if (!adjusted && R.message.empty()) R.message = why;
    }
  }
  return adjusted;
}

// No motion was kept at the chosen angle, and some that reached were refused by a judgement of
// the attempt: a collision (either stage) or a brake that cannot hold the joint.
bool AdjustmentStage::judged_refused() const {
  return std::any_of(R.adjustment.attempts.begin(), R.adjustment.attempts.end(),
                     [](const ActiveAttempt& at) { return collision_judged(at) || brake_judged(at); });
}

// Every motion that reaches the chosen angle is refused by a judgement (it collides in either
// stage, or the brake cannot hold the joint): the study chooses
// again among set C within the bands the healthy joints reach, less the angles refused so far;
// for a cyclic joint only nearer the angle it coasts to than every refused one (the healthy
// joints then take the arm less far from its pose). False: no other member of set C (the
// refusals stand); else the chosen angle is tried.
std::optional<AdjustmentStage::NextAngle> AdjustmentStage::next_angle(const std::vector<double>& refused_angles) const {
  const Joint& P = robot.joints()[k];
  AngleIntervals reach = band_union(bands);
  const double margin = reach.empty() ? 0.0 : 0.5 * kRadPerDeg;  // as the re-choice within a band
  if (reach.empty()) reach = {{P.lower, P.upper}};
  double w = INFINITY;  // cyclic: strictly nearer the rest angle
  if (cyclic)
    for (double a : refused_angles) w = std::min(w, std::abs(a - rest_angle) - 1e-9);
  AngleIntervals allowed;  // the bands within the window, less half a step around each refused angle
  for (const auto& iv : reach) {
    std::vector<std::pair<double, double>> parts = {
        {std::max({P.lower, iv.first + margin, rest_angle - w}), std::min({P.upper, iv.second - margin, rest_angle + w})}};
    for (double a : refused_angles) {
      std::vector<std::pair<double, double>> cut;
      for (auto [x, y] : parts) {
        if (x < a - 0.5 * lo.step) cut.emplace_back(x, std::min(y, a - 0.5 * lo.step));
        if (y > a + 0.5 * lo.step) cut.emplace_back(std::max(x, a + 0.5 * lo.step), y);
      }
      parts = std::move(cut);
    }
    for (auto [x, y] : parts)
      if (x <= y) allowed.emplace_back(x, y);
  }
  // Nearest the rest angle first (cyclic), else nearest the study's own angle.
  const double ref = cyclic ? rest_angle : R.unrestricted_best_angle;
  std::sort(allowed.begin(), allowed.end(), [&](const auto& x, const auto& y) {
    auto d = [&](const std::pair<double, double>& v) { return std::abs(std::clamp(ref, v.first, v.second) - ref); };
    return d(x) < d(y);
  });
  NextAngle next{R.lock, 0, 0};
  for (const auto& iv : allowed)
    if (choose_lock_angle(robot, next.lock, s.q_at_failure, lo, iv.first, iv.second)) {
      next.lo = iv.first, next.hi = iv.second;
      return next;
    }
  return std::nullopt;
}

bool AdjustmentStage::choose_away_from_collisions(std::vector<double>& refused_angles) {
  refused_angles.push_back(R.adjustment.target);
  std::optional<NextAngle> next = next_angle(refused_angles);
  if (!next) return false;
  const Joint& P = robot.joints()[k];
  const double alo = next->lo, ahi = next->hi;
  const auto& A = R.adjustment.attempts;
  const bool collides = std::any_of(A.begin(), A.end(), collision_judged);
  const bool slips = std::any_of(A.begin(), A.end(), brake_judged);
  std::ostringstream m;
  m << "; every motion that reaches " << R.adjustment.target * kDegPerRad << " deg "
    << (collides && slips ? "collides or needs more than its brake holds"
                          : slips ? "needs more than its brake holds" : "collides")
    << ", so the angle is chosen again among set C within [" << alo * kDegPerRad << ", " << ahi * kDegPerRad << "] deg";
  if (cyclic) m << " (nearer " << rest_angle * kDegPerRad << " deg, where " << P.name << " coasts to)";
  R.lock = std::move(next->lock);
  R.lock_note += m.str();
  allow_lo = alo, allow_hi = ahi;
  return true;
}

// The configuration is chosen again from where the arm actually is once the passive joint is
// braked; if that moves the choice to another angle, the adjustment is planned for it (from the
// state at failure: nothing has been executed yet).
void AdjustmentStage::rechoose_from_braked() {
  for (int round = 0; round < 3; ++round) {
    const double braked_at = R.adjustment.target;
    choose_lock_angle(robot, R.lock, R.adjustment.q_post_brake, lo, allow_lo, allow_hi, true);
    if (std::abs(R.lock.best_angle - braked_at) < 1e-12) break;
    AdjustmentResult other;
    const std::string keep = R.message;
    // The same kind of motion as the one that reached: its active joint and controller, and
    // rest to rest unless it was braked in motion.
    AdjustmentOptions same = ao;
    same.active.kind = ActiveSpec::Kind::Joint;
    same.active.joints = {R.adjustment.active};
    if (R.adjustment.passive.active_joints.size() > 1)  // ocp: the same joints at once
      same.active.kind = ActiveSpec::Kind::Several, same.active.joints = R.adjustment.passive.active_joints;
    same.passive.controller = R.adjustment.passive.controller;
    same.other_controllers = false;
    if (!R.adjustment.passive.brake_in_motion && same.passive.brake == "auto") same.passive.brake = "settled";
    if (!attempt(R.lock.best_angle, other, same) || !other.passive.settled) {
      // The other angle cannot be reached: keep the braked one and choose among its members.
      R.message = keep;
      choose_lock_angle(robot, R.lock, R.adjustment.q_post_brake, lo, braked_at, braked_at, true);
      break;
    }
    // The decision is the first round's (why this kind of motion), re-planned at the new angle.
    std::ostringstream d;
    d << R.adjustment.decision << "; re-planned at " << R.lock.best_angle * kDegPerRad
      << " deg, the study's choice from where the brake at " << braked_at * kDegPerRad << " deg left the arm";
    other.decision = d.str();
    R.adjustment = std::move(other);
  }
}

// The entries [from, to) of the motions refused by a judgement (collision or brake), less those the deciding
// round's own attempts list (same angle).
std::string AdjustmentStage::listed(size_t from, size_t to) const {
  std::string l;
  for (size_t i = from; i < to; ++i) {
    const Collided& c = collided[i];
    const bool own = c.angle == R.adjustment.target &&
                     std::any_of(R.adjustment.attempts.begin(), R.adjustment.attempts.end(), [&](const ActiveAttempt& a) {
                       return a.controller == c.at.controller && a.active == c.at.active && a.joints == c.at.joints &&
                              a.message == c.at.message;
                     });
    if (!own) l += (l.empty() ? "" : ", ") + c.text;
  }
  return l;
}

// No motion reaches: the treatment is infeasible, the motion written and reported one that
// collides, where one did (the finding).
bool AdjustmentStage::refused() {
  R.status = 3;
  const std::string l = listed(0, collided_last_round);
  if (!l.empty()) R.message += "; earlier, refused by a collision or the brake: " + l;
  R.message += cap_note;
  if (first_collided && !judged_refused()) R.adjustment = std::move(*first_collided);
  if (R.adjustment.passive_collision_checked) {  // the kept motion's contact (R.message names each attempt's)
    RC.passive = R.adjustment.passive_collision;
    RC.passive_pair = RC.passive.pair;
  }
  if (R.adjustment.healthy_collision_checked) {  // its way back, judged within the attempts
    RC.healthy = R.adjustment.healthy_collision;
    RC.healthy_pair = RC.healthy.pair;
  }
  return false;
}

// The motion ran but the passive joint did not settle at the target within t_max.
bool AdjustmentStage::not_settled() {
  R.status = 3;
  std::ostringstream m;
  m << "adjustment: the passive joint " << robot.joints()[k].name << " did not settle at the target "
    << R.lock.best_angle * kDegPerRad << " deg within t_max = " << po.t_max << " s (it ended at "
    << R.adjustment.passive.passive_final * kDegPerRad << " deg)";
  if (R.gravity.norm() > 0) {
    // On the ground the unactuated joint hangs: gravity, not coasting, decides where it rests.
    double peak = 0;
    for (int i = 0; i < 72; ++i)
      peak = std::max(peak, std::abs(model.gravity_torque(R.adjustment.passive.active_final, i * M_PI / 36)(1)));
    m << ". With gravity the passive joint is pulled toward the angle where its link hangs "
         "(gravity torque about its axis up to "
      << peak << " N m, torque at the target "
      << model.gravity_torque(R.adjustment.passive.active_final, R.lock.best_angle)(1)
      << " N m): the treatment can lock it only at a rest angle of gravity for some set-point of "
         "the active joint, not at an angle chosen for the workspace; run the scenario in orbit "
         "(no gravity field) for the planned lock angle (docs/defaults.md, on the ground)";
  }
  R.message = m.str();
  return false;
}

// The passive stage's motion clear of collisions (judged within the attempts, or checked here).
bool AdjustmentStage::passive_motion_clear() {
  if (world.active() && R.adjustment.passive_collision_checked) {
    RC.passive = R.adjustment.passive_collision;  // judged within the attempts: clear
  } else if (world.active()) {
    // The passive stage moves the active and the passive joint only.
    const Series& S = R.adjustment.passive.series;
    const int a = R.adjustment.active;
    std::vector<Eigen::VectorXd> Q(S.t.size(), s.q_at_failure);
    for (size_t m = 0; m < S.t.size(); ++m) Q[m](a) = S.qa[m], Q[m](k) = S.qp[m];
    if (stage_collides(world, "the passive-stage motion", S.t, Q, RC.passive, RC.passive_pair, R)) return false;
  }
  return true;
}

bool AdjustmentStage::run() {
  judge_healthy_within_attempts();
  bool adjusted = first_attempts();
  // At most adjustment.rechoices more angles after a refusal by a judgement (collision or brake).
  const size_t cap = static_cast<size_t>(std::max(0, s.adjustment.rechoices));
  std::vector<double> refused_angles;
  while (!adjusted && judged_refused() && refused_angles.size() < cap) {
    if (!choose_away_from_collisions(refused_angles)) break;  // no other member of set C: the refusals stand
    adjusted = attempt(R.lock.best_angle, R.adjustment, wider ? ao : paper);
  }
  if (!adjusted && judged_refused() && refused_angles.size() == cap) {  // stopped by the cap: say what is left
    std::vector<double> tried = refused_angles;
    tried.push_back(R.adjustment.target);
    if (const std::optional<NextAngle> next = next_angle(tried)) {
      std::ostringstream m;
      m << "; set C's next angle, " << next->lock.best_angle * kDegPerRad << " deg, was not tried: "
        << cap << " other angle" << (cap == 1 ? " was" : "s were")
        << " tried after the first refusal (adjustment.rechoices: " << cap << "; raise it to try more)";
      cap_note = m.str();
    }
  }
  if (adjusted && R.adjustment.passive.settled) rechoose_from_braked();
  R.stage_times.push_back({"underactuated", sw.lap()});
  if (adjusted && R.adjustment.passive.settled) R.message.clear();  // an earlier attempt's refusal is not the outcome
  if (adjusted && !R.adjustment.active_joint.empty()) R.active_joint = R.adjustment.active_joint;
  if (adjusted && R.adjustment.passive.settled && !collided.empty()) {
    const std::string l = listed(0, collided.size());
    if (!l.empty()) R.adjustment.decision += "; other motions refused by a collision or the brake: " + l;
  }
  if (!adjusted) return refused();
  if (!R.adjustment.passive.settled) return not_settled();
  R.lock_angle = R.adjustment.lock_angle;
  return passive_motion_clear();
}

}  // namespace

bool adjustment_stage(Run& run, const Arm& arm, const CollisionWorld& world, Dynamics& dyn, Study& study,
                      TreatmentResult& R) {
  run.progress("underactuated adjustment", 0.0);
  return AdjustmentStage(run, arm, world, dyn, study, R).run();
}

}  // namespace freeswing::stages
