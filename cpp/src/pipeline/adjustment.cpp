#include "freeswing/pipeline/adjustment.hpp"

#include <cstdio>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>

#include "freeswing/core/error.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/dynamics/brake_hold.hpp"
#include "freeswing/dynamics/controller.hpp"
#include "freeswing/dynamics/several_cruise.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/ik/ik.hpp"
#include "freeswing/trajectory/trajectory.hpp"

namespace freeswing {

namespace {
// An angle for a message: "%.6g deg", or "%.6g rad" where degrees would overflow (1e308 rad was
// "inf deg").
std::string angle_text(double rad) {
  char b[48];
  const double d = rad * kDegPerRad;
  if (std::isfinite(d)) std::snprintf(b, sizeof b, "%.6g deg", d);
  else std::snprintf(b, sizeof b, "%.6g rad", rad);
  return b;
}

// The passive joint's target must lie within its limits (one message for every entry point).
void check_target(const Joint& P, double target) {
  if (target >= P.lower - 1e-9 && target <= P.upper + 1e-9) return;
  std::ostringstream s;
  s << "target: " << angle_text(target) << " is outside the limits of " << P.name << " ["
    << P.lower * kDegPerRad << ", " << P.upper * kDegPerRad << "] deg";
  throw InputError(s.str());
}

// The brake's holding torque over both parts, and its ratio to the brake torque.
void combine_holding(AdjustmentResult& r) {
  r.peak_holding_torque = r.passive_holding_torque, r.peak_holding_time = r.passive_holding_time;
  r.peak_holding_stage = std::isfinite(r.passive_holding_torque) ? "passive" : "";
  const double h = r.healthy.peak_holding_torque;
  if (!r.healthy.t.empty() && std::isfinite(h) && !(h <= r.peak_holding_torque))
    r.peak_holding_torque = h, r.peak_holding_time = r.healthy.peak_holding_time, r.peak_holding_stage = "healthy";
  r.holding_torque_ratio = r.brake_torque > 0 ? r.peak_holding_torque / r.brake_torque : NAN;
}

// The passive stage's part: every recorded sample from the brake on (its torque there is the
// brake's holding torque, passive_joint_torque), and the brake torque in force.
void passive_holding(AdjustmentResult& r) {
  const size_t n = static_cast<size_t>(r.q_failure.size());
  const Series& S = r.passive.series;
  const double tb = r.passive.passive_settle_time;
  HoldPeak pk;
  if (std::isfinite(tb) && r.passive_joint_torque.size() == S.t.size() * n)
    for (size_t i = 0; i < S.t.size(); ++i)
      if (S.t[i] >= tb) pk.add(S.t[i], r.passive_joint_torque[i * n + r.failed]);
  r.passive_holding_torque = pk.torque, r.passive_holding_time = pk.time;
  r.brake_torque = r.limits.has_brake_torque(r.failed) ? r.limits.brake_torque(r.failed) : 0;
  const auto& src = r.limits.brake_torque_source;  // a MotionLimits built by hand may leave it empty
  r.brake_torque_source = r.brake_torque > 0 && static_cast<int>(src.size()) > r.failed ? src[r.failed] : "";
  combine_holding(r);
}

// "the brake of J4 cannot hold it: the healthy-joint stage needs 143 N m at t = 2.35 s, above its
// brake torque 120 N m (scenario)".
constexpr const char* kBrakeSlips = "the brake of ";
std::string brake_message(const Robot& robot, const AdjustmentResult& r, const char* stage, double torque, double t) {
  std::ostringstream s;
  s << kBrakeSlips << robot.joints()[r.failed].name << " cannot hold it: " << stage << " needs " << torque
    << " N m at t = " << t << " s, above its brake torque " << r.brake_torque << " N m ("
    << (r.brake_torque_source == "file" ? "robot file" : r.brake_torque_source) << ")";
  return s.str();
}
}  // namespace


ReducedModel adjustment_model(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                              const AdjustmentOptions& o) {
  const std::vector<int> c = active_candidates(robot.n(), failed, o.active);
  return ReducedModel(robot, failed, q, c.empty() ? several_active_joints(robot.n(), failed, o.active).front() : c.front(),
                      o.gravity, dq);
}

// Stage 1 by a several-joint controller (ocp) moving `active` at once: fills r as the
// single-joint stage does, from the whole-arm series of its simulated motion.
void run_several_stage(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                       const std::vector<int>& active, double target, const AdjustmentOptions& o,
                       const ControllerInfo& ctl, const PassiveResult* warm, int warm_active, AdjustmentResult& r) {
  const int n = robot.n();
  const ReducedModel model(robot, failed, q, active.front(), o.gravity, dq);
  r.failed = failed;
  r.active = active.front();
  r.active_joint = robot.joints()[r.active].name;
  r.axis_relation = to_string(model.axis_relation());
  r.q_failure = q;
  r.dq_failure = dq.size() ? dq : Eigen::VectorXd::Zero(n);
  r.pose_at_failure = fk(robot, q.data());
  r.target = target;
  r.limits = motion_limits(robot, o.limits);
  check_target(robot.joints()[failed], target);
  SeveralJointsProblem p;
  p.robot = &robot, p.failed = failed, p.q = q, p.dq = r.dq_failure, p.active = active, p.gravity = o.gravity;
  p.target = target, p.o = o.passive, p.o.controller = ctl.spec.name;
  if (ctl.spec.name != o.passive.controller) p.o.params.clear();  // the asked controller's own
  p.friction = friction_for(model, o.passive);
  p.max_velocity = r.limits.velocity, p.max_acceleration = r.limits.acceleration, p.max_torque = r.limits.torque;
  p.warm = warm, p.warm_active = warm_active;
  r.passive_options = p.o;
  r.passive_options.friction = p.friction;
  r.passive_options.active_max_velocity = r.limits.velocity(r.active);
  r.passive_options.active_max_acceleration = r.limits.acceleration(r.active);
  r.passive = ctl.make()->run_several(p);
  if (!r.passive.refusal.empty()) return;  // no motion: nothing below to fill
  r.passive.limits.velocity_source = r.limits.velocity_source[r.active];
  r.passive.limits.acceleration_source = r.limits.acceleration_source[r.active];
  r.lock_angle = r.passive.passive_final;
  r.q_post_brake = r.passive.q_final;
  r.q_post_brake(failed) = r.lock_angle;
  r.max_ee_excursion = o.max_ee_excursion;
  const Series& S = r.passive.series;
  r.passive_excursion.resize(S.t.size());
  double ex = 0;
  for (size_t i = 0; i < S.t.size(); ++i) {
    r.passive_excursion[i] = (fk(robot, &S.Q[i * n]).p - r.pose_at_failure.p).norm();
    ex = std::max(ex, r.passive_excursion[i]);
  }
  r.passive_max_ee_excursion = ex;
  r.passive_joint_torque = S.Tau;
  passive_holding(r);
}

void run_passive_stage(const Robot& robot, const ReducedModel& model, double target, const AdjustmentOptions& o,
                       AdjustmentResult& r) {
  r.failed = model.passive_joint();
  r.active = model.active_joint();
  r.active_joint = robot.joints()[r.active].name;
  r.axis_relation = to_string(model.axis_relation());
  r.q_failure = model.q0();
  r.dq_failure = model.dq_at_failure().size() ? model.dq_at_failure() : Eigen::VectorXd::Zero(robot.n());
  r.pose_at_failure = fk(robot, r.q_failure.data());
  r.target = target;
  r.limits = motion_limits(robot, o.limits);
  check_target(robot.joints()[r.failed], target);
  PassiveOptions po = o.passive;
  // The active joint's rate limits: the scenario's (if any) applied like everywhere else.
  po.active_max_velocity = r.limits.velocity(r.active);
  po.active_max_acceleration = r.limits.acceleration(r.active);
  r.passive_options = po;
  r.passive_options.friction = friction_for(model, po);
  r.passive = adjust_passive(model, target, po);
  if (!r.passive.refusal.empty()) return;  // the controller cannot: r.passive.refusal says why
  r.passive.limits.velocity_source = r.limits.velocity_source[r.active];
  r.passive.limits.acceleration_source = r.limits.acceleration_source[r.active];
  r.lock_angle = r.passive.passive_final;
  r.q_post_brake = r.q_failure;
  r.q_post_brake(r.active) = r.passive.active_final;
  r.q_post_brake(r.failed) = r.lock_angle;
  r.max_ee_excursion = o.max_ee_excursion;
  double ex = 0;
  Eigen::VectorXd q = r.q_failure;
  const Series& S = r.passive.series;
  r.passive_excursion.resize(S.t.size());
  for (size_t i = 0; i < S.t.size(); ++i) {
    q(r.active) = S.qa[i], q(r.failed) = S.qp[i];
    r.passive_excursion[i] = (fk(robot, q.data()).p - r.pose_at_failure.p).norm();
    ex = std::max(ex, r.passive_excursion[i]);
  }
  r.passive_max_ee_excursion = ex;
  // Every joint's torque along the passive stage: the accelerations of the two moving joints
  // from the reduced model, the rest from the full arm's Newton-Euler.
  const int n = robot.n();
  KDL::ChainIdSolver_RNE rne(robot.chain(), KDL::Vector(o.gravity.x(), o.gravity.y(), o.gravity.z()));
  KDL::JntArray kq(n), kdq(n), kddq(n), ktau(n);
  KDL::Wrenches fext(robot.chain().getNrOfSegments(), KDL::Wrench::Zero());
  r.passive_joint_torque.assign(S.t.size() * n, NAN);
  const double mu = r.passive_options.friction;
  for (size_t i = 0; i < S.t.size(); ++i) {
    const bool braked = std::isfinite(r.passive.passive_settle_time) && S.t[i] >= r.passive.passive_settle_time;
    Eigen::Matrix2d M;
    Eigen::Vector2d hg;
    model.evaluate(S.qa[i], S.qp[i], S.dqa[i], braked ? 0.0 : S.dqp[i], M, hg);
    Eigen::Vector2d dd;
    if (braked)
      dd << (S.tau[i] - hg(0)) / M(0, 0), 0.0;
    else
      dd = M.ldlt().solve(Eigen::Vector2d(S.tau[i], -mu * S.dqp[i]) - hg);
    kq.data = r.q_failure;
    kq(r.active) = S.qa[i], kq(r.failed) = S.qp[i];
    kdq.data.setZero(), kddq.data.setZero();
    kdq(r.active) = S.dqa[i], kdq(r.failed) = braked ? 0.0 : S.dqp[i];
    kddq(r.active) = dd(0), kddq(r.failed) = dd(1);
    rne.CartToJnt(kq, kdq, kddq, fext, ktau);
    for (int j = 0; j < n; ++j) r.passive_joint_torque[i * n + j] = j == r.active ? S.tau[i] : ktau(j);
  }
  passive_holding(r);
}

namespace {

std::string deg(double rad) {
  std::ostringstream s;
  s.precision(5);
  s << rad * kDegPerRad;
  return s.str();
}

std::string jn(int i) { return "J" + std::to_string(i + 1); }

// The angle of `bands` (one joint's) nearest to target; NaN when empty.
double nearest_in(const AngleIntervals& v, double target) {
  double best = NAN;
  for (auto [a, b] : v) {
    const double c = std::clamp(target, a, b);
    if (std::isnan(best) || std::abs(c - target) < std::abs(best - target)) best = c;
  }
  return best;
}

// The collision judgement of an attempt that reached: its whole-arm passive-stage motion (the
// two moving joints over q at failure, or every joint of a several-joint motion) against
// o.collision, certified between the samples. A contact refuses the attempt, naming the time
// and the pair, so that the next attempt is tried.
constexpr const char* kCollides = "the passive-stage motion collides at t = ";
constexpr const char* kHealthyCollides = "the healthy-joint stage collides at t = ";
void judge_healthy(const Robot& robot, const AdjustmentOptions& o, AdjustmentResult& tr, ActiveAttempt& at);
void judge_collision(const Robot& robot, const AdjustmentOptions& o, AdjustmentResult& tr, ActiveAttempt& at) {
  if (!o.collision || !o.collision->active() || !at.reached) return;
  const Series& S = tr.passive.series;
  const int n = static_cast<int>(tr.q_failure.size());
  std::vector<Eigen::VectorXd> Q(S.t.size(), tr.q_failure);
  for (size_t m = 0; m < S.t.size(); ++m)
    if (S.n_all == n)
      Q[m] = Eigen::Map<const Eigen::VectorXd>(&S.Q[m * n], n);
    else
      Q[m](tr.active) = S.qa[m], Q[m](tr.failed) = S.qp[m];
  tr.passive_collision = check_motion(*o.collision, S.t, Q);
  tr.passive_collision_checked = true;
  if (tr.passive_collision.ok) {
    if (o.healthy_final) judge_healthy(robot, o, tr, at);
    return;
  }
  std::ostringstream m;
  m << kCollides << tr.passive_collision.time << " s: " << tr.passive_collision.pair;
  at.reached = false;
  at.message = m.str();
}

// The healthy-joint stage from the attempt's braked state, to the final configuration the
// caller chooses for it (AdjustmentOptions::healthy_final), kept in `tr` (healthy_judged_from):
// the caller's own healthy stage from the same final configuration is this one. False where it
// is not run here (no hook, no configuration) or cannot keep the limits (the caller says why).
bool healthy_of_attempt(const Robot& robot, const AdjustmentOptions& o, AdjustmentResult& tr) {
  if (tr.healthy_judged_from.size()) return true;
  if (!o.healthy_final) return false;
  const Eigen::VectorXd fq = o.healthy_final(tr);
  if (!fq.size()) return false;
  AdjustmentResult h;  // what run_healthy_stage reads of the braked state
  h.failed = tr.failed, h.lock_angle = tr.lock_angle, h.q_post_brake = tr.q_post_brake;
  h.pose_at_failure = tr.pose_at_failure, h.passive_options = tr.passive_options, h.limits = tr.limits;
  h.brake_torque = tr.brake_torque, h.brake_torque_source = tr.brake_torque_source;
  run_healthy_stage(robot, fq, "judged", o, h);
  // A stage the brake cannot hold is judged (judge_brake); other refusals are the caller's.
  if (!h.healthy.refusal.empty() || h.healthy.t.empty() || (h.status != 0 && h.brake_refusal.empty())) return false;
  tr.healthy_judged_from = fq;
  tr.healthy = std::move(h.healthy);
  tr.final_q = std::move(h.final_q), tr.final_q_source = h.final_q_source;
  tr.healthy_done = h.healthy_done, tr.q_final = std::move(h.q_final);
  tr.ee_position_error = h.ee_position_error, tr.ee_attitude_error = h.ee_attitude_error;
  combine_holding(tr);
  return true;
}

// The healthy-joint stage against o.collision: a contact refuses the attempt as a passive-stage
// one does, so that the next attempt (or, in the treatment, another lock angle) is tried. A
// healthy motion that cannot keep the limits is left to the caller (not judged here: it says
// why). The series is kept either way (a refused one is the finding).
void judge_healthy(const Robot& robot, const AdjustmentOptions& o, AdjustmentResult& tr, ActiveAttempt& at) {
  if (!healthy_of_attempt(robot, o, tr)) return;
  const int n = robot.n();
  std::vector<Eigen::VectorXd> Q;
  Q.reserve(tr.healthy.t.size());
  for (size_t m = 0; m < tr.healthy.t.size(); ++m) Q.push_back(Eigen::Map<const Eigen::VectorXd>(&tr.healthy.Q[m * n], n));
  tr.healthy_collision = check_motion(*o.collision, tr.healthy.t, Q);
  tr.healthy_collision_checked = true;
  if (tr.healthy_collision.ok) return;
  std::ostringstream m;
  m << kHealthyCollides << tr.healthy_collision.time << " s: " << tr.healthy_collision.pair;
  at.reached = false;
  at.message = m.str();
}

// The brake's judgement of an attempt that reached (where a brake torque is given): the torque
// the braked joint must hold over the passive stage after the brake, then over the healthy-joint
// stage from the attempt's braked state (run here if the collision judgement did not), within
// the brake torque; more refuses the attempt, naming the stage, the time and both torques, so
// that the next attempt is tried. Without a hook the healthy stage is checked when it runs
// (run_healthy_stage: status 3).
void judge_brake(const Robot& robot, const AdjustmentOptions& o, AdjustmentResult& tr, ActiveAttempt& at) {
  if (!at.reached || !(tr.brake_torque > 0)) return;
  if (tr.passive_holding_torque > tr.brake_torque) {
    at.reached = false;
    at.message = brake_message(robot, tr, "the passive stage after the brake", tr.passive_holding_torque,
                               tr.passive_holding_time);
    return;
  }
  if (!healthy_of_attempt(robot, o, tr)) return;
  if (tr.healthy.peak_holding_torque > tr.brake_torque) {
    at.reached = false;
    at.message = brake_message(robot, tr, "the healthy-joint stage", tr.healthy.peak_holding_torque,
                               tr.healthy.peak_holding_time);
  }
}

// Both judgements of an attempt that reached: collisions (either stage), then the brake.
void judge_attempt(const Robot& robot, const AdjustmentOptions& o, AdjustmentResult& tr, ActiveAttempt& at) {
  judge_collision(robot, o, tr, at);
  judge_brake(robot, o, tr, at);
}

// Refused because the brake cannot hold the braked joint.
bool slipped(const ActiveAttempt& at) { return at.message.rfind(kBrakeSlips, 0) == 0; }

// Refused for a collision of either stage (the next attempt is tried).
bool collided(const ActiveAttempt& at) {
  return at.message.rfind(kCollides, 0) == 0 || at.message.rfind(kHealthyCollides, 0) == 0;
}

}  // namespace

bool run_passive_stage(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                       double target, const AdjustmentOptions& o, AdjustmentResult& r) {
  const std::vector<int> cand = active_candidates(robot.n(), failed, o.active);
  // Bad input is an InputError, not a refusal of every attempt.
  check_passive_options(o.passive);
  find_controller(o.passive.controller);
  robot.check_q(q, "q");
  check_target(robot.joints()[failed], target);
  // The state at failure (dq's size, finiteness, magnitude) is checked by building one model
  // here: inside the attempts below a refusal is a finding about that attempt, not bad input.
  if (!cand.empty()) (void)ReducedModel(robot, failed, q, cand.front(), o.gravity, dq);
  // Single-joint controllers over the single candidates; the several-joint one (ocp) after them.
  const bool asked_several = find_controller(o.passive.controller).spec.several_joints;
  std::vector<std::string> controllers;
  if (!asked_several) controllers.push_back(o.passive.controller);
  if (o.other_controllers || asked_several)
    for (const auto& c : controller_registry())
      if (c.spec.name != o.passive.controller && !c.spec.several_joints) controllers.push_back(c.spec.name);
  // Several joints asked for: the single-joint motions of its joints are only warm starts.
  const bool several = o.active.kind == ActiveSpec::Kind::Several || asked_several;
  const bool one_asked = o.active.kind == ActiveSpec::Kind::Joint || o.active.kind == ActiveSpec::Kind::Side;
  const std::vector<int> several_set = one_asked ? cand : several_active_joints(robot.n(), failed, o.active);
  const std::vector<int> warm_cand = several ? several_set : cand;
  if (several) controllers = {"pd-shooting"};
  std::vector<ActiveAttempt> attempts;
  std::optional<AdjustmentResult> best, unsettled, collides;  // collides: the first that reached but collides
  std::optional<AdjustmentResult> slips;  // the first that reached but its brake cannot hold
  int best_attempt = -1;
  for (const std::string& ctl : controllers) {
    for (size_t i = 0; i < warm_cand.size(); ++i) {
      ActiveAttempt at;
      at.controller = ctl;
      at.active = warm_cand[i];
      AdjustmentResult tr;
      // Every candidate's model is as valid as the one built above: bad input has thrown there.
      const ReducedModel model(robot, failed, q, warm_cand[i], o.gravity, dq);
      AdjustmentOptions oc = o;
      oc.passive.controller = ctl;
      if (ctl != o.passive.controller) oc.passive.params.clear();  // the asked controller's own
      run_passive_stage(robot, model, target, oc, tr);
      if (!tr.passive.refusal.empty()) {
        at.message = tr.passive.refusal;
      } else {
        at.reached = tr.passive.settled;
        at.closest = tr.passive.passive_final;
        if (at.reached)
          at.passive_settle_time = tr.passive.passive_settle_time;
        else
          at.message = "the passive joint did not settle at the target within t_max (it ended at " +
                       deg(tr.passive.passive_final) + " deg)";
      }
      // Only a motion that would be chosen is checked (not the warm starts of several joints).
      if (!several && at.reached && (!best || at.passive_settle_time < best->passive.passive_settle_time))
        judge_attempt(robot, o, tr, at);
      attempts.push_back(at);
      if (!at.reached && at.message.rfind("the passive joint did not settle", 0) == 0 && !unsettled)
        unsettled = tr;
      if (collided(at) && !collides) collides = tr;
      if (slipped(at) && !slips) slips = tr;
      if (at.reached && (!best || at.passive_settle_time < best->passive.passive_settle_time)) {
        best = std::move(tr);
        best_attempt = static_cast<int>(attempts.size()) - 1;
      }
      // The paper's choice (the first candidate) is kept whenever it reaches.
      if (best && i == 0 && !several) break;
    }
    if (best) break;
  }
  // Several joints at once: asked for (ocp, or the several-joint controller asked), or auto once
  // no single joint reaches: cruise (cheap) and then ocp, each only where the necessary
  // condition below allows (docs/dynamics.md, "When auto tries several joints").
  std::vector<const ControllerInfo*> multis;
  {
    const ControllerInfo* asked = nullptr;
    const ControllerInfo* ocp = nullptr;
    for (const auto& c : controller_registry()) {
      if (!c.spec.several_joints) continue;
      if (c.spec.name == o.passive.controller) asked = &c;
      if (c.spec.name == "ocp" || !ocp) ocp = &c;
    }
    if (asked)
      multis = {asked};
    else if (several && ocp)
      multis = {ocp};
    else if (o.active.kind == ActiveSpec::Kind::Auto && o.other_controllers)
      for (const auto& c : controller_registry())
        if (c.spec.several_joints) multis.push_back(&c);
  }
  const bool auto_multi = !several && !asked_several;
  // The necessary condition of auto (several_cruise.hpp, cyclic_reach_bound): a cyclic passive
  // joint braked at rest lies within rest ± Σ_j v_j sqrt(M̄_pp M̄_jj)/μ whatever moves it.
  std::string out_of_reach;
  const bool cyclic_all =
      !several_set.empty() && passive_cyclic_with(robot, failed, several_set, q, o.gravity, dq);
  if (auto_multi) {
    // cruise in auto only for a cyclic joint, which rest to rest cannot move: elsewhere single
    // joints and ocp reach with shorter motions (cruise's take the arm far from its pose).
    multis.erase(std::remove_if(multis.begin(), multis.end(),
                                [&](const ControllerInfo* c) { return c->spec.name == "cruise" && !cyclic_all; }),
                 multis.end());
  }
  if (auto_multi && !multis.empty() && !several_set.empty()) {
    const ReducedModel model(robot, failed, q, several_set.front(), o.gravity, dq);
    if (cyclic_all) {
      const double mu = friction_for(model, o.passive);
      const Eigen::VectorXd dq0 = dq.size() ? dq : Eigen::VectorXd::Zero(robot.n());
      const double rest = q(failed) + (mass_matrix(robot, q) * dq0)(failed) / mu;
      const double bound = cyclic_reach_bound(robot, failed, several_set, motion_limits(robot, o.limits).velocity, mu);
      if (std::abs(target - rest) > bound) {
        std::ostringstream s;
        s << "not tried: " << robot.joints()[failed].name << " is cyclic, so wherever several joints brake it at rest it "
          << "lies within " << deg(rest) << " +- " << deg(bound) << " deg (the momentum bound of its coupling within "
          << "the speed limits), and the target is " << deg(std::abs(target - rest)) << " deg from that rest angle";
        out_of_reach = s.str();
      }
    }
  }
  // auto: cruise reached the target but was refused for a collision. ocp is then not tried at
  // this target: it knows no obstacles either and costs about ten cruise runs; the treatment
  // tries another lock angle instead (docs/dynamics.md, "When auto tries several joints").
  std::string cruise_collided;
  for (const ControllerInfo* multi : multis) {
    if (best && !several) break;  // auto: a single joint (or an earlier several-joint motion) reaches
    std::vector<int> set = several_set;
    // cruise's passive-stage motion with a self contact of bodies a < b: only the joints a+1..b
    // set their relative pose, so cruise without them cannot bring that pair into contact; it is
    // tried again without them (at most twice), while the joint stays cyclic with the rest.
    for (int fewer_round = 0;; ++fewer_round) {
      ActiveAttempt at;
      at.controller = multi->spec.name;
      at.active = set.front();
      at.joints = set;
      if (!out_of_reach.empty()) {
        at.message = out_of_reach;
        attempts.push_back(at);
        break;
      }
      if (auto_multi && !cruise_collided.empty() && multi->spec.name != "cruise") {
        at.message = "not tried: " + cruise_collided;
        attempts.push_back(at);
        break;
      }
      AdjustmentResult tr;
      run_several_stage(robot, failed, q, dq, set, target, o, *multi, best ? &best->passive : nullptr,
                        best ? best->active : -1, tr);
      if (!tr.passive.refusal.empty()) {
        at.message = tr.passive.refusal;
      } else {
        at.reached = tr.passive.settled;
        at.closest = tr.passive.passive_final;
        at.passive_settle_time = tr.passive.passive_settle_time;
      }
      if (at.reached && (several || !best)) judge_attempt(robot, o, tr, at);
      if (collided(at) && !collides) collides = tr;
      if (slipped(at) && !slips) slips = tr;
      const bool is_cruise = auto_multi && multi->spec.name == "cruise";
      if (is_cruise && collided(at) && cruise_collided.empty())
        cruise_collided = "cruise reaches the target, but its motion collides (" + at.message +
                          "), so another lock angle is tried instead";
      const Contact c = tr.passive_collision.contact;
      attempts.push_back(at);
      // Asked for several joints: the several-joint motion is the answer; auto: it reaches where no single joint did.
      if (at.reached && (several || !best)) {
        best = std::move(tr);
        best_attempt = static_cast<int>(attempts.size()) - 1;
      } else if (several) {
        best.reset();
      }
      if (best || !is_cruise || fewer_round >= 2 || at.message.rfind(kCollides, 0) != 0 || c.other < 0) break;
      const int lo_body = std::min(c.body, c.other), hi_body = std::max(c.body, c.other);
      std::vector<int> fewer;
      for (int j : set)
        if (j < lo_body || j >= hi_body) fewer.push_back(j);  // joint j (0-based) moves body j + 1
      if (fewer.empty() || fewer.size() == set.size() || !passive_cyclic_with(robot, failed, fewer, q, o.gravity, dq))
        break;
      set = std::move(fewer);
    }
  }
  // Closest angles of the refused attempts from the bands, where they were computed.
  for (auto& at : attempts)
    if (std::isnan(at.closest))
      for (const auto& b : r.bands)
        if (b.joint == at.active && b.joints.empty() == at.joints.empty()) at.closest = nearest_in(b.intervals, target);
  std::vector<ActiveJointBand> bands = std::move(r.bands);
  if (!best) {
    // Reached by none: every refused attempt's closest angle, from a coarse band where none was computed.
    for (auto& at : attempts) {
      if (!std::isnan(at.closest) || !at.joints.empty()) continue;
      const ReducedModel model(robot, failed, q, at.active, o.gravity, dq);
      PassiveOptions po = o.passive;
      const MotionLimits L = motion_limits(robot, o.limits);
      po.active_max_velocity = L.velocity(at.active), po.active_max_acceleration = L.acceleration(at.active);
      at.closest = nearest_in(reachable_band(model, po, 9), target);
    }
    // A motion that reached but collides first (its series and contact are the finding), else one
    // whose brake cannot hold, else one that did not settle.
    const bool kept = collides || slips || unsettled;
    if (collides) r = std::move(*collides);
    else if (slips) r = std::move(*slips);
    else if (unsettled) r = std::move(*unsettled);
    else r = AdjustmentResult{};
    r.bands = std::move(bands);
    r.attempts = attempts;
    r.active_spec = o.active.text();
    r.failed = failed;
    r.target = target;
    if (!kept) {
      r.active = cand.empty() ? warm_cand.front() : cand.front();
      r.active_joint = robot.joints()[r.active].name;
      r.q_failure = q;
      r.dq_failure = dq.size() ? dq : Eigen::VectorXd::Zero(robot.n());
      r.pose_at_failure = fk(robot, q.data());
      r.limits = motion_limits(robot, o.limits);
      r.passive_options = o.passive;
    }
    std::ostringstream s;
    s << "no controller brings " << robot.joints()[failed].name << " to rest at " << deg(target) << " deg:";
    for (const auto& at : attempts) {
      s << " [" << at.controller << ", active " << jn(at.active);
      if (std::isfinite(at.closest)) s << ", closest " << deg(at.closest) << " deg";
      s << "] " << at.message << ";";
    }
    r.message = s.str();
    r.message.pop_back();
    return false;
  }
  r = std::move(*best);
  r.bands = std::move(bands);
  r.attempts = attempts;
  r.active_spec = o.active.text();
  std::ostringstream d;
  const ActiveAttempt& w = attempts[best_attempt];
  d << w.controller << " with ";
  if (w.joints.empty()) d << jn(w.active);
  else
    for (size_t i = 0; i < w.joints.size(); ++i) d << (i ? "+" : "") << jn(w.joints[i]);
  if (!w.joints.empty() && several)
    d << ": as asked (several joints at once)";
  else if (best_attempt == 0)
    d << (cand.size() > 1 ? ": the paper's choice (the failed joint's neighbour) reaches the target"
                          : ": as asked");
  else {
    d << (w.joints.empty() ? ": the earliest brake (" : ": no single joint reaches the target; several at once brake it at (")
      << w.passive_settle_time << " s)" << (w.joints.empty() ? " among the joints that reach the target" : "") << "; passed over:";
    auto who = [&](const ActiveAttempt& a) {  // controller/J2, or controller/J2+J3+… for several
      std::string t = a.controller + "/" + (a.joints.empty() ? jn(a.active) : "");
      for (size_t j = 0; j < a.joints.size(); ++j) t += (j ? "+" : "") + jn(a.joints[j]);
      return t;
    };
    for (size_t i = 0; i < attempts.size(); ++i)
      if (static_cast<int>(i) == best_attempt)
        continue;
      else if (!attempts[i].reached)
        d << " " << who(attempts[i])
          << (collided(attempts[i]) || slipped(attempts[i])   ? " (" + attempts[i].message + "),"
              : attempts[i].message.rfind("not tried", 0) == 0 ? " (not tried),"
                                                                : " (does not reach),");
      else
        d << " " << who(attempts[i]) << " (brakes later, at "
          << attempts[i].passive_settle_time << " s),";
    d.seekp(-1, std::ios_base::end);
    d << " ";
  }
  r.decision = d.str();
  while (!r.decision.empty() && r.decision.back() == ' ') r.decision.pop_back();
  return true;
}

Eigen::VectorXd nearest_final_configuration(const Robot& robot, const AdjustmentResult& r) {
  IkSolutions sol;
  ik_locked(robot, r.failed, r.lock_angle, r.pose_at_failure, sol);
  Eigen::VectorXd best;
  double best_d = INFINITY;
  for (int i = 0; i < sol.size(); ++i) {
    const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(sol[i], robot.n());
    const double d = joint_motion(robot, r.q_post_brake, q).norm();
    if (d < best_d) best_d = d, best = q;
  }
  return best;
}

void run_healthy_stage(const Robot& robot, const Eigen::VectorXd& final_q, const std::string& source,
                       const AdjustmentOptions& o, AdjustmentResult& r) {
  robot.check_q(final_q, "final_q");
  // Re-solved at the angle the brake caught (within tol_q of the target), so the end-effector
  // returns to the pose at failure.
  Eigen::VectorXd target = final_q;
  target(r.failed) = r.lock_angle;
  if (!track_pose(robot, r.failed, target, r.pose_at_failure.p, r.pose_at_failure.R, 1e-12))
    target = final_q, target(r.failed) = r.lock_angle;
  r.final_q = target;
  r.final_q_source = source;
  HealthyOptions ho;
  ho.gains = r.passive_options.gains;
  ho.dt = r.passive_options.dt;
  ho.t_max = r.passive_options.t_max;
  ho.gravity = o.gravity;
  ho.tol_q = o.healthy_tol_q;
  ho.record_dt = o.healthy_record_dt;
  ho.limits = r.limits;
  ho.excursion_from = r.pose_at_failure.p;
  r.healthy = adjust_healthy(robot, r.failed, r.lock_angle, r.q_post_brake, target, ho);
  r.brake_refusal.clear();
  combine_holding(r);
  if (!r.healthy.refusal.empty()) {
    r.status = 3;
    r.message = r.healthy.refusal;
    return;
  }
  r.healthy_done = true;
  r.q_final = r.healthy.q_reached;
  const Frame F = fk(robot, r.q_final.data());
  r.ee_position_error = (F.p - r.pose_at_failure.p).norm();
  r.ee_attitude_error = rotation_error(F.R, r.pose_at_failure.R).norm();
  if (r.healthy.max_ee_excursion > o.max_ee_excursion) {
    std::ostringstream s;
    s << "healthy-joint stage: the motion to the final configuration takes the end-effector "
      << r.healthy.max_ee_excursion << " m from its pose at failure, more than max_ee_excursion_m = "
      << o.max_ee_excursion << " m";
    r.status = 3;
    r.message = s.str();
  } else if (r.brake_torque > 0 && r.healthy.peak_holding_torque > r.brake_torque) {
    r.brake_refusal = brake_message(robot, r, "the healthy-joint stage", r.healthy.peak_holding_torque,
                                    r.healthy.peak_holding_time);
    r.status = 3;
    r.message = "adjustment: " + r.brake_refusal;
  }
}

AdjustmentResult adjust(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                        double target, const Eigen::VectorXd* final_q, const AdjustmentOptions& o) {
  robot.check_q(q, "q");
  require(std::isfinite(target), "target: must be finite");
  AdjustmentResult r;
  check_passive_options(o.passive);
  // The asked controller's own parameters, checked up front (a name it does not declare is bad input).
  (void)controller_params(find_controller(o.passive.controller).spec, o.passive.params, "params");
  if (o.band_samples > 0)
    r.bands = reachable_bands(robot, failed, q, dq, o.gravity, o.passive, motion_limits(robot, o.limits),
                              o.band_samples);
  // With a brake torque, every attempt's healthy-joint stage is judged within the attempts too
  // (judge_brake), to the final configuration the stage below would take.
  AdjustmentOptions oj = o;
  if (!oj.healthy_final && motion_limits(robot, o.limits).has_brake_torque(failed))
    oj.healthy_final = [&](const AdjustmentResult& a) -> Eigen::VectorXd {
      if (final_q) return *final_q;
      return nearest_final_configuration(robot, a);
    };
  if (!run_passive_stage(robot, failed, q, dq, target, oj, r)) {
    r.status = 3;
    r.message = "adjustment: " + r.message;
    return r;
  }
  Eigen::VectorXd fq;
  std::string source = "given";
  if (final_q) {
    robot.check_q(*final_q, "final_q");
    if (std::abs((*final_q)(r.failed) - target) > 0.01 * kRadPerDeg) {
      std::ostringstream s;
      s << "final_q: its " << robot.joints()[r.failed].name << " entry " << angle_text((*final_q)(r.failed))
        << " is not the target " << angle_text(target);
      throw InputError(s.str());
    }
    fq = *final_q;
  } else {
    fq = nearest_final_configuration(robot, r);
    source = "ik-nearest";
    if (!fq.size()) {
      std::ostringstream s;
      s << "final_q: no configuration with " << robot.joints()[r.failed].name << " at "
        << r.lock_angle * kDegPerRad << " deg reaches the pose at failure; give final_q";
      throw InputError(s.str());
    }
  }
  if (r.healthy_judged_from.size() == fq.size() && r.healthy_judged_from == fq)
    r.final_q_source = source;  // judged within the attempts from this configuration: that motion
  else
    run_healthy_stage(robot, fq, source, o, r);
  return r;
}

}  // namespace freeswing
