#include "freeswing/pipeline/treatment.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include "freeswing/core/arm_scale.hpp"
#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/dynamics/controller.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/dwwikp/dwwikp_branch.hpp"

namespace freeswing {

namespace {

using Clock = std::chrono::steady_clock;

struct Stopwatch {
  Clock::time_point t0 = Clock::now();
  double lap() {
    const auto t = Clock::now();
    const double s = std::chrono::duration<double>(t - t0).count();
    t0 = t;
    return s;
  }
};

// The map's grid, bounded before any stage runs: the scenario's box, or without one the cube
// the arm can reach (the sum of its link offsets around the first joint), at the map's cell.
void check_map_size(const Scenario& s, const Robot& robot, double budget) {
  const double per_cell = map_bytes_per_cell(parse_map_mode(s.map.mode), robot.n());
  const double cell = s.map.cell > 0 ? s.map.cell : default_cell(arm_reach(robot));  // 0: the arm's
  double cells = 1;
  std::string what;
  if (s.map.box) {
    for (int a = 0; a < 3; ++a) cells *= std::ceil(((*s.map.box)(a + 3) - (*s.map.box)(a)) / cell);
    what = "the cells of map.box";
  } else {
    double reach = 0;
    for (int i = 0; i < robot.n(); ++i) reach += robot.after(i).translation().norm();
    cells = std::pow(std::ceil(2 * reach / cell) + 2, 3);
    what = "the cells of the arm's reach cube (give map.box to bound it)";
  }
  try {
    caps::check_count(cells, caps::kGridCells, "map.cell", what);
    caps::check_count(cells * per_cell, budget, "map.cell", "the map's memory in bytes for " + what);
  } catch (const InputError& e) {  // "map.cell: …" → "<file>: field 'map.cell': …"
    const std::string m = e.what(), f = "map.cell: ";
    throw InputError(s.path + ": field 'map.cell': " + (m.compare(0, f.size(), f) == 0 ? m.substr(f.size()) : m));
  }
}

// Every task's start and goal inside the map's box: map.box, or the ball the arm can reach (no
// point is farther from joint 1 than the sum of the link offsets). A goal outside cannot be in
// the map, so it is refused here rather than reported infeasible after every stage has run.
void check_task_points(const Scenario& s, const Robot& robot) {
  const Eigen::Vector3d j1 = robot.base().translation();
  double reach = 0;
  for (int i = 0; i < robot.n(); ++i) reach += robot.after(i).translation().norm();
  const double margin = 1e-6 * (1 + reach);
  auto num = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", x);
    return std::string(b);
  };
  auto point = [&](const Eigen::Vector3d& p) { return "(" + num(p.x()) + ", " + num(p.y()) + ", " + num(p.z()) + ") m"; };
  for (size_t ti = 0; ti < s.planning.tasks.size(); ++ti) {
    const ScenarioTask& t = s.planning.tasks[ti];
    for (const auto& [what, p] : {std::make_pair(std::string("goal"), std::optional<Eigen::Vector3d>(t.goal)),
                                  std::make_pair(std::string("start"), t.start)}) {
      if (!p) continue;
      const std::string f = s.path + ": field 'planning.tasks[" + std::to_string(ti) + "]." + what + "': ";
      if (s.map.box) {
        const auto& b = *s.map.box;
        for (int a = 0; a < 3; ++a)
          if ((*p)(a) < b(a) - margin || (*p)(a) > b(a + 3) + margin)
            throw InputError(f + point(*p) + " is outside map.box [" + num(b(0)) + ", " + num(b(1)) + ", " +
                             num(b(2)) + "] .. [" + num(b(3)) + ", " + num(b(4)) + ", " + num(b(5)) + "] m");
      }
      const double d = (*p - j1).norm();
      if (!(d <= reach + margin))
        throw InputError(f + point(*p) + " is " + num(d) + " m from joint 1, beyond the arm's reach of " +
                         num(reach) + " m (outside any map of this arm)");
    }
  }
}

// "at t = 12.3 s: link L3 and obstacle 'truss'" for a motion that collides.
std::string motion_message(const CollisionWorld& w, const MotionCheck& m) {
  std::ostringstream o;
  o << "collides at t = " << m.time << " s: " << w.describe(m.contact);
  return o.str();
}

// The world of the robot's shapes and the scenario's obstacles (meshes read, shapes checked),
// with no task endpoint inside an obstacle.
std::unique_ptr<CollisionWorld> collision_world(const Scenario& s, const Robot& robot) {
  std::unique_ptr<CollisionWorld> world;
  try {
    world = std::make_unique<CollisionWorld>(robot, s.obstacles, s.collision);
  } catch (const InputError& e) {
    throw InputError(s.path + ": " + e.what());
  }
  for (size_t ti = 0; ti < s.planning.tasks.size(); ++ti) {
    const ScenarioTask& t = s.planning.tasks[ti];
    const std::string w = s.path + ": field 'planning.tasks[" + std::to_string(ti) + "].";
    for (const auto& [what, p] : {std::make_pair(std::string("goal"), std::optional<Eigen::Vector3d>(t.goal)),
                                  std::make_pair(std::string("start"), t.start)}) {
      if (!p) continue;
      const int o = world->obstacle_at(*p);
      if (o >= 0) {
        std::ostringstream e;
        e << w << what << "': [" << p->x() << ", " << p->y() << ", " << p->z() << "] m lies inside obstacle '"
          << world->obstacles()[o].name << "'";
        throw InputError(e.str());
      }
    }
  }
  return world;
}

// What the collision settings leave unchecked, said in summary.json's collision.warnings (and by
// the CLI): obstacles the arm has no shapes to strike, or lies too short to reach, and a
// self-collision check with nothing to check.
std::vector<std::string> collision_warnings(const CollisionWorld& w, const Scenario& s) {
  std::vector<std::string> out;
  const Robot& robot = w.robot();
  bool shapes = false;
  double shape_reach = 0;  // m, about each body's frame
  for (const auto& body : w.bodies())
    for (const Shape& sh : body) shapes = true, shape_reach = std::max(shape_reach, sh.reach());
  if (!shapes && !s.obstacles.empty())
    out.push_back("robot '" + robot.name() + "' carries no collision shapes: its " +
                  std::to_string(s.obstacles.size()) + " obstacle(s) are not checked (give its DH joints " +
                  "collision: {radius: R}, or its URDF links <collision> elements)");
  if (shapes && s.collision.self && w.self_pairs().empty())
    out.push_back("collision.self is true, but no two non-adjacent links of robot '" + robot.name() +
                  "' both carry shapes: no self-collision is checked");
  // Every robot point lies within this distance of the base origin.
  double reach = robot.base().translation().norm() + shape_reach + w.clearance();
  for (int i = 0; i < robot.n(); ++i) reach += robot.after(i).translation().norm();
  if (shapes)
    for (const Obstacle& o : w.obstacles()) {
      Eigen::Vector3d lo, hi;
      o.shape.bounds(lo, hi);
      const double d = Eigen::Vector3d::Zero().cwiseMax(lo).cwiseMin(hi).norm();
      if (d > reach) {
        std::ostringstream m;
        m.precision(3);
        m << "obstacle '" << o.name << "' lies " << d << " m from the base, beyond the " << reach
          << " m any part of the arm can reach: it can never be struck (a misplaced obstacle?)";
        out.push_back(m.str());
      }
    }
  return out;
}

// An adjustment stage's motion, given as its written series (times t, configurations Q): the
// arm has to make it, so a contact anywhere along it makes the treatment infeasible (exit 3),
// the message naming the stage, the time and the pair. Writes the check (closest approach) to
// `out` either way.
bool stage_collides(const CollisionWorld& w, const std::string& stage, const std::vector<double>& t,
                    const std::vector<Eigen::VectorXd>& Q, MotionCheck& out, std::string& pair,
                    TreatmentResult& R) {
  out = check_motion(w, t, Q);
  if (out.ok) return false;
  pair = out.pair;
  R.status = 3;
  R.message = "adjustment: " + stage + " " + motion_message(w, out);
  return true;
}

}  // namespace

const char* to_string(StopAfter s) {
  switch (s) {
    case StopAfter::Study: return "study";
    case StopAfter::Adjustment: return "adjustment";
    case StopAfter::Plan: return "plan";
    case StopAfter::Trajectory: break;
  }
  return "trajectory";
}

StopAfter parse_stop_after(const std::string& s) {
  for (StopAfter v : {StopAfter::Study, StopAfter::Adjustment, StopAfter::Plan, StopAfter::Trajectory})
    if (s == to_string(v)) return v;
  throw InputError("stop_after: '" + s + "' is not one of: study, adjustment, plan, trajectory");
}

void check_scenario(const Scenario& s, const TreatmentOptions& topt) {
  const Robot robot = Robot::from_file(s.robot_path, s.robot_chain);
  const int k = robot.joint_index(s.failed_joint, s.path + ": field 'failed_joint'");
  if (s.q_at_failure.size() != robot.n())
    throw InputError(s.path + ": field 'q_at_failure_deg': expected " + std::to_string(robot.n()) +
                     " angles for robot '" + robot.name() + "', got " + std::to_string(s.q_at_failure.size()));
  for (int i = 0; i < robot.n(); ++i)
    if (s.q_at_failure(i) < robot.joints()[i].lower - 1e-9 || s.q_at_failure(i) > robot.joints()[i].upper + 1e-9)
      throw InputError(s.path + ": field 'q_at_failure_deg': J" + std::to_string(i + 1) +
                       " is outside its joint limits");
  const double budget = caps::memory_budget(topt.memory_budget_bytes, "memory_cap");
  check_map_size(s, robot, budget);
  check_task_points(s, robot);
  collision_world(s, robot);
  try {
    motion_limits(robot, s.limits, s.path + ": field 'limits'");
    AdjustmentOptions ao;
    ao.gravity = s.gravity ? *s.gravity : Eigen::Vector3d::Zero();
    adjustment_model(robot, k, s.q_at_failure, s.dq_at_failure, ao);
  } catch (const InputError& e) {
    throw InputError(s.path + ": " + e.what());
  }
}

const char* to_string(Outcome o) { return o == Outcome::Done ? "done" : "infeasible"; }

const char* to_string(Stage s) {
  switch (s) {
    case Stage::StateAtFailure: return "state at failure";
    case Stage::LockAngle: return "lock angle";
    case Stage::Adjustment: return "adjustment";
    case Stage::Healthy: return "healthy-joint stage";
    case Stage::Map: return "map";
    case Stage::Planning: return "planning";
    case Stage::Trajectory: break;
  }
  return "trajectory";
}

namespace {

TreatmentResult run_stages(const Scenario& s, const TreatmentOptions& topt);

// The outcome and its stage, from what the stages left in R: the last stage that ran decided it
// (stage_times lists the stages that ran to their end; a task says whether it has a path).
void decide_outcome(TreatmentResult& R) {
  R.outcome = R.status == 0 ? Outcome::Done : Outcome::Infeasible;
  const auto ran = [&](const char* name) {
    for (const auto& [n, t] : R.stage_times)
      if (n == name) return true;
    return false;
  };
  if (R.collision.at_failure) R.stage = Stage::StateAtFailure;
  else if (!ran("lock_angle")) R.stage = Stage::Adjustment;  // the joint coasts to rest outside its limits
  else if (!ran("underactuated")) R.stage = Stage::LockAngle;
  else if (!ran("healthy")) R.stage = Stage::Adjustment;
  else if (!ran("map")) R.stage = Stage::Healthy;
  else if (!ran("planning")) R.stage = Stage::Map;
  else {
    R.stage = Stage::Trajectory;
    for (const TaskResult& T : R.tasks)
      if (R.status != 0 && !T.main.found) {
        R.stage = Stage::Planning;
        break;
      }
  }
}

}  // namespace

TreatmentResult treat(const Scenario& s, const TreatmentOptions& topt) {
  TreatmentResult R = run_stages(s, topt);
  decide_outcome(R);
  if (R.outcome == Outcome::Done && topt.stop_after == StopAfter::Study) R.stage = Stage::LockAngle;
  if (R.outcome == Outcome::Done && topt.stop_after == StopAfter::Adjustment) R.stage = Stage::Healthy;
  if (R.outcome == Outcome::Done && topt.stop_after == StopAfter::Plan) R.stage = Stage::Planning;
  return R;
}

namespace {

TreatmentResult run_stages(const Scenario& s, const TreatmentOptions& topt) {
  check_scenario(s, topt);  // every input check before any stage's work
  TreatmentResult R;
  R.scenario = s;
  auto progress = [&](const char* st, double f) {
    if (topt.progress) topt.progress(st, f);
  };
  Stopwatch sw;
  const Robot robot = Robot::from_file(s.robot_path, s.robot_chain);
  R.robot_name = robot.name();
  R.reach = arm_reach(robot);
  const int k = robot.joint_index(s.failed_joint, s.path + ": field 'failed_joint'");
  R.failed = k;
  if (s.q_at_failure.size() != robot.n())
    throw InputError(s.path + ": field 'q_at_failure_deg': expected " + std::to_string(robot.n()) +
                     " angles for robot '" + robot.name() + "', got " + std::to_string(s.q_at_failure.size()));
  for (int i = 0; i < robot.n(); ++i)
    if (!within_limits(robot.joints()[i], s.q_at_failure(i)))
      throw InputError(s.path + ": field 'q_at_failure_deg': J" + std::to_string(i + 1) +
                       " is outside its joint limits");
  R.pose_at_failure = fk(robot, s.q_at_failure.data());
  R.limits = motion_limits(robot, s.limits, s.path + ": field 'limits'");
  R.gravity = s.gravity ? *s.gravity : Eigen::Vector3d::Zero();
  R.max_ee_excursion = s.adjustment.max_ee_excursion_m ? *s.adjustment.max_ee_excursion_m : INFINITY;
  const double budget = topt.memory_budget_bytes;

  // Collisions: the world of the robot's shapes and the scenario's obstacles.
  const std::unique_ptr<CollisionWorld> world = collision_world(s, robot);
  auto& RC = R.collision;
  RC.active = world->active();
  RC.obstacles = s.obstacles;
  RC.clearance = world->clearance();
  for (auto [a, b] : world->self_pairs()) RC.self_pairs.emplace_back(world->body_name(a), world->body_name(b));
  RC.warnings = collision_warnings(*world, s);
  RC.allowed_pairs = world->allowed_pairs();
  RC.matrix_source = world->matrix_source();
  {
    Contact c;
    if (world->active() && CollisionQuery(*world).collides(s.q_at_failure.data(), &c)) {
      RC.at_failure = true;
      RC.at_failure_pair = world->describe(c);
      RC.at_failure_depth = world->penetration_depth(s.q_at_failure.data(), c);
      R.status = 3;
      std::ostringstream m;
      m.precision(3);
      m << "the configuration at failure already collides: " << RC.at_failure_pair << " (penetration "
        << RC.at_failure_depth * 1000 << " mm; allow the pair with collision.allowed_pairs if the model is wrong)";
      R.message = m.str();
      return R;
    }
  }

  // The reduced model first: it says whether the passive joint can be driven at all.
  AdjustmentOptions ao;
  ao.gravity = R.gravity;
  ao.limits = s.limits;
  ao.max_ee_excursion = R.max_ee_excursion;
  PassiveOptions& po = ao.passive;
  po.controller = s.adjustment.controller;
  if (s.adjustment.omega_n) po.gains.omega_n = *s.adjustment.omega_n;
  if (s.adjustment.zeta) po.gains.zeta = *s.adjustment.zeta;
  if (s.adjustment.friction) po.friction = *s.adjustment.friction;
  po.dt = s.adjustment.dt;
  po.t_max = s.adjustment.t_max;
  po.params = s.adjustment.params;
  po.brake = s.adjustment.brake;
  ao.active = parse_active_spec(s.adjustment.active, s.path + ": field 'adjustment.active'");
  ao.collision = world->active() ? world.get() : nullptr;  // a colliding motion refuses its attempt
  const ReducedModel model = adjustment_model(robot, k, s.q_at_failure, s.dq_at_failure, ao);
  R.active_joint = robot.joints()[model.active_joint()].name;
  R.axis_relation = to_string(model.axis_relation());
  const double mu = friction_for(model, po);

  // The lock angles each healthy joint can bring the passive joint to rest at (summary.json's
  // reachable_bands): the study marks the angles outside all of them, and its default choice
  // passes them over while a reachable angle ties (docs/lock_angle.md).
  // Computed on demand, when the study's set B is not empty: a study that ends there (most rows of
  // a mission atlas) does not pay for the dynamics simulations.
  check_passive_options(po);
  std::vector<ActiveJointBand> bands;
  bool bands_done = false;
  auto compute_bands = [&]() -> const std::vector<ActiveJointBand>& {
    if (!bands_done && ao.band_samples > 0)
      bands = reachable_bands(robot, k, s.q_at_failure, s.dq_at_failure, ao.gravity, po, R.limits, ao.band_samples);
    bands_done = true;
    R.adjustment.bands = bands;  // in summary.json whatever decides the row
    return bands;
  };

  // 1. Lock-angle study.
  LockAngleOptions lo;
  lo.reachable_bands_on_demand = [&] { return band_union(compute_bands()); };
  lo.step = s.lock_angle.step;
  if (s.lock_angle.range) lo.has_range = true, lo.range_lo = s.lock_angle.range->first, lo.range_hi = s.lock_angle.range->second;
  lo.threshold_rule = s.lock_angle.absolute_thresholds ? ThresholdRule::Absolute : s.lock_angle.threshold_rule;
  lo.top_fraction = s.lock_angle.top_fraction, lo.relative_margin = s.lock_angle.margin;
  lo.limits = R.limits;  // the time to reach a configuration within the run's limits
  lo.w_min = s.lock_angle.w_min, lo.kappa_max = s.lock_angle.kappa_max, lo.s_min = s.lock_angle.s_min;
  lo.samples = s.lock_angle.samples, lo.seeds = s.lock_angle.seeds, lo.seed = s.seed;
  lo.cell = s.lock_angle.cell, lo.char_length = s.lock_angle.characteristic_length;
  lo.choose = parse_choose_rule(topt.choose.empty() ? s.lock_angle.choose : topt.choose);
  lo.converge = s.lock_angle.converge;
  IkOptions iko;
  if (s.ik.multistart_seeds > 0) iko.multistart_seeds = s.ik.multistart_seeds;
  if (s.ik.sweep_samples > 0) iko.sweep_samples = s.ik.sweep_samples;
  lo.ik = iko;
  lo.memory_cap_bytes = budget;
  lo.progress = [&](const char* st, double f) { progress("lock angle", f); (void)st; };
  lo.collision = world.get();  // a colliding configuration is never chosen
  // A cyclic joint's angle does not enter the reduced model (docs/method.md §4): rest to rest it
  // coasts to one angle whatever moves, so only braking it in motion moves it. The study sweeps
  // the band the healthy joints can bring it to that way (the hull of their union, its gaps
  // marked unreachable); without bands, the natural rest angle is the only lock angle.
  const bool cyclic = passive_is_cyclic(model);
  AngleIntervals cyclic_band;
  // Where the joint ends untreated: a cyclic one where it coasts to, another at its angle at
  // failure (the reference of the re-choice after a collision, below).
  double rest_angle = s.q_at_failure(k);
  if (cyclic) {
    // The band sets the sweep itself: needed now, whatever the study finds.
    lo.reachable_bands = band_union(compute_bands());
    lo.reachable_bands_on_demand = nullptr;
    const Joint& J = robot.joints()[k];
    for (auto [a, b] : lo.reachable_bands) {
      a = std::max(a, J.lower), b = std::min(b, J.upper);
      if (a <= b) cyclic_band.emplace_back(a, b);
    }
    const double rest0 = natural_rest_angle(model, mu);
    rest_angle = rest0;
    std::ostringstream m;
    m.precision(6);
    if (cyclic_band.empty()) {
      double rest = rest0;
      if (rest > J.upper || rest < J.lower) rest = std::remainder(rest, 2 * M_PI);
      m << R.active_joint << " cannot drive " << J.name
        << " (nothing in the reduced model depends on its angle): it coasts to rest at " << rest * kDegPerRad
        << " deg, the only possible lock angle";
      if (!bands.empty()) m << " (no healthy joint can move it braked in motion within its limits)";
      R.lock_note = m.str();
      if (rest < J.lower || rest > J.upper) {
        R.status = 3;
        R.message = "adjustment: " + R.lock_note + ", outside the joint's limits";
        return R;
      }
      lo.has_range = true, lo.range_lo = rest, lo.range_hi = rest;
    } else {
      // The band's ends less the re-choice's 0.5 deg margin (the bands step at 10 ms, the motion at dt).
      const double margin = 0.5 * kRadPerDeg;
      double a = cyclic_band.front().first, b = cyclic_band.back().second;
      if (b - a > 2 * margin) a += margin, b -= margin;
      // Narrower than one step of the sweep: one angle, the one it coasts to (no motion needed).
      if (b - a < lo.step) a = b = std::clamp(rest0, a, b);
      lo.has_range = true, lo.range_lo = a, lo.range_hi = b;
      R.reach_lo = cyclic_band.front().first, R.reach_hi = cyclic_band.back().second;
      m << J.name << " is cyclic (nothing in the reduced model depends on its angle; rest to rest it coasts to "
        << rest0 * kDegPerRad << " deg): the study sweeps the band the healthy joints can brake it at in motion, [";
      for (size_t i = 0; i < cyclic_band.size(); ++i)
        m << (i ? "] U [" : "") << cyclic_band[i].first * kDegPerRad << ", " << cyclic_band[i].second * kDegPerRad;
      m << "] deg";
      R.lock_note = m.str();
    }
    if (lo.range_hi - lo.range_lo < lo.step) {
      // With one possible angle the thresholds cannot select anything: keep every configuration
      // there (set B = set A) and let the rule pick; the summary carries the indices.
      lo.threshold_rule = ThresholdRule::Absolute;
      lo.w_min = -INFINITY, lo.kappa_max = INFINITY, lo.s_min = -INFINITY;
      R.lock_note += "; thresholds waived (one possible angle)";
    }
  }
  R.lock = lock_angle_study(robot, k, R.pose_at_failure, s.q_at_failure, lo);
  if (cyclic && !R.lock.ok && R.lock.set_a_count > 0 && R.lock.set_b_count == 0 && std::isfinite(lo.w_min)) {
    // No configuration within the band passes the thresholds: waive them there, as for the one
    // rest angle (the study then ranks set A within the band by the rule; the note says so).
    const std::string why = R.lock.message;
    lo.threshold_rule = ThresholdRule::Absolute;
    lo.w_min = -INFINITY, lo.kappa_max = INFINITY, lo.s_min = -INFINITY;
    R.lock = lock_angle_study(robot, k, R.pose_at_failure, s.q_at_failure, lo);
    R.lock_note += "; thresholds waived within the band (" + why + ")";
  }
  R.stage_times.push_back({"lock_angle", sw.lap()});
  if (!R.lock.ok) {
    R.status = 3;
    R.message = R.lock.message + (R.lock_note.empty() ? "" : " (" + R.lock_note + ")");
    return R;
  }
  R.unrestricted_best_angle = R.lock.best_angle;
  // The bands the study used (it asked for them: its set B is not empty), for the re-choices below.
  lo.reachable_bands = band_union(compute_bands());
  lo.reachable_bands_on_demand = nullptr;
  if (topt.stop_after == StopAfter::Study) return R;

  // 2. Underactuated adjustment of the passive joint through its active neighbour. If the
  // controller cannot reach the study's angle, re-choose among the angles it can reach (set C
  // within the passive joint's reachable settling range) and try once more.
  progress("underactuated adjustment", 0.0);
  // The motions refused for a collision by the rounds that did not decide (a round's own
  // attempts are in its result): said in the decision, or in the message when none reaches.
  struct Collided {
    double angle;
    ActiveAttempt at;
    std::string text;
  };
  std::vector<Collided> collided;  // each motion once
  size_t collided_last_round = 0;  // where the last failed round's entries begin
  std::optional<AdjustmentResult> first_collided;  // the first motion that reached but collides
  auto attempt = [&](double angle, AdjustmentResult& out, const AdjustmentOptions& opts) -> bool {
    out = AdjustmentResult{};
    out.bands = bands;
    if (run_passive_stage(robot, k, s.q_at_failure, s.dq_at_failure, angle, opts, out)) return true;
    collided_last_round = collided.size();
    for (const ActiveAttempt& at : out.attempts)
      if (at.message.rfind("the passive-stage motion collides", 0) == 0 ||
          at.message.rfind("the healthy-joint stage collides", 0) == 0) {
        std::ostringstream m;
        m << at.controller << "/J" << at.active + 1;
        for (size_t j = 1; j < at.joints.size(); ++j) m << "+J" << at.joints[j] + 1;
        m << " at " << angle * kDegPerRad << " deg (" << at.message << ")";
        if (std::none_of(collided.begin(), collided.end(), [&](const Collided& c) { return c.text == m.str(); }))
          collided.push_back({angle, at, m.str()});
      }
    if (((out.passive_collision_checked && !out.passive_collision.ok) ||
         (out.healthy_collision_checked && !out.healthy_collision.ok)) && !first_collided)
      first_collided = out;
    // Reached by none: keep the closest attempt's result (if it ran) and say why. One that did
    // not settle ends the treatment; one that reached but collides lets the next options be tried.
    R.message = std::string("adjustment: ") + out.message;
    return out.passive.series.t.size() > 0 && !out.passive.settled;
  };
  double allow_lo = -INFINITY, allow_hi = INFINITY;
  // The healthy-joint stage is judged within the attempts (AdjustmentOptions::healthy_final):
  // from an attempt's braked state, to the configuration the treatment would then choose for it
  // (as the re-choice after the brake below: its angle if the choice stays there, else the
  // braked angle's own best member), so that a motion whose way back collides is refused while
  // other motions and angles can still be tried.
  if (world->active())
    ao.healthy_final = [&](const AdjustmentResult& r) -> Eigen::VectorXd {
      LockAngleResult L = R.lock;
      if (choose_lock_angle(robot, L, r.q_post_brake, lo, allow_lo, allow_hi, true) &&
          std::abs(L.best_angle - r.target) < 1e-12)
        return L.best_q;
      if (choose_lock_angle(robot, L, r.q_post_brake, lo, r.target, r.target, true)) return L.best_q;
      return {};
    };
  // What the re-choice's note says of a failed attempt whose kept motion reached but collides.
  auto unless_collides = [&]() -> std::string {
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
  };
  // Re-choose the lock angle within `reach` (the interval nearest the study's angle first) and
  // try once more with `opts`.
  // skip: an angle just tried with the same options; chosen again, it is not tried twice.
  auto rechoose = [&](AngleIntervals reach, const AdjustmentOptions& opts, const std::string& who,
                      double skip = NAN) -> bool {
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
    if (!rechosen && alo <= ahi && lo.threshold_rule != ThresholdRule::Absolute) {
      // No member of set C is reachable: rank set A within the reachable range by the same rule
      // (a relative rule finds the best there; absolute thresholds would only be failed again).
      LockAngleOptions within = lo;
      within.has_range = true, within.range_lo = alo, within.range_hi = ahi;
      LockAngleResult L2 = lock_angle_study(robot, k, R.pose_at_failure, s.q_at_failure, within);
      if (L2.ok) {
        R.lock = std::move(L2);
        rechosen = true;
        how = "the study re-run over the reachable range, set B by the same rule";
      } else {
        std::ostringstream m;
        m << "; over the reachable range [" << alo * kDegPerRad << ", " << ahi * kDegPerRad
          << "] deg the lock-angle study finds nothing either: " << L2.message;
        R.message += m.str();
      }
    }
    if (rechosen) {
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
    return false;
  };
  // The order (docs/dynamics.md, "Any healthy joint as the active one"): the paper's neighbour
  // rest to rest, at the study's angle and then re-chosen within its reachable range (the
  // paper's treatment, unchanged wherever it reaches); then every active joint, controller and
  // brake mode that `active`/`brake` allow, at the study's angle and within the union of the
  // healthy joints' bands.
  AdjustmentOptions paper = ao;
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
  const bool wider = ao.active.kind == ActiveSpec::Kind::Auto || ao.passive.brake == "auto" || ao.other_controllers;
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
  // Every motion that reaches the chosen angle collides (in either stage): the study chooses
  // again among set C within the bands the healthy joints reach, less the angles refused so far;
  // for a cyclic joint only nearer the angle it coasts to than every refused one (the healthy
  // joints then take the arm less far from its pose). At most kCollisionRechoices more angles.
  constexpr size_t kCollisionRechoices = 3;
  std::vector<double> refused_angles;
  auto collision_refused = [&] {
    const AdjustmentResult& a = R.adjustment;
    return (a.passive_collision_checked && !a.passive_collision.ok) ||
           (a.healthy_collision_checked && !a.healthy_collision.ok);
  };
  while (!adjusted && collision_refused() && refused_angles.size() < kCollisionRechoices) {
    refused_angles.push_back(R.adjustment.target);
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
    LockAngleResult L = R.lock;
    bool chosen = false;
    double alo = 0, ahi = 0;
    for (const auto& iv : allowed)
      if (choose_lock_angle(robot, L, s.q_at_failure, lo, iv.first, iv.second)) {
        chosen = true, alo = iv.first, ahi = iv.second;
        break;
      }
    if (!chosen) break;  // no other member of set C: the refusals stand
    std::ostringstream m;
    m << "; every motion that reaches " << R.adjustment.target * kDegPerRad << " deg collides, so the angle is "
      << "chosen again among set C within [" << alo * kDegPerRad << ", " << ahi * kDegPerRad << "] deg";
    if (cyclic) m << " (nearer " << rest_angle * kDegPerRad << " deg, where " << P.name << " coasts to)";
    R.lock = std::move(L);
    R.lock_note += m.str();
    allow_lo = alo, allow_hi = ahi;
    adjusted = attempt(R.lock.best_angle, R.adjustment, wider ? ao : paper);
  }
  if (adjusted && R.adjustment.passive.settled) {
    // The configuration is chosen again from where the arm actually is once the passive joint
    // is braked; if that moves the choice to another angle, the adjustment is planned for it
    // (from the state at failure: nothing has been executed yet).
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
  R.stage_times.push_back({"underactuated", sw.lap()});
  if (adjusted && R.adjustment.passive.settled) R.message.clear();  // an earlier attempt's refusal is not the outcome
  if (adjusted && !R.adjustment.active_joint.empty()) R.active_joint = R.adjustment.active_joint;
  // The entries [from, to), less those the deciding round's own attempts list (same angle).
  auto listed = [&](size_t from, size_t to) {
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
  };
  if (adjusted && R.adjustment.passive.settled && !collided.empty()) {
    const std::string l = listed(0, collided.size());
    if (!l.empty()) R.adjustment.decision += "; other motions refused for a collision: " + l;
  }
  if (!adjusted) {
    R.status = 3;
    const std::string l = listed(0, collided_last_round);
    if (!l.empty()) R.message += "; earlier, refused for a collision: " + l;
    // The motion written and reported is one that collides, where one did (the finding).
    if (first_collided && !collision_refused()) R.adjustment = std::move(*first_collided);
    if (R.adjustment.passive_collision_checked) {  // the kept motion's contact (R.message names each attempt's)
      RC.passive = R.adjustment.passive_collision;
      RC.passive_pair = RC.passive.pair;
    }
    if (R.adjustment.healthy_collision_checked) {  // its way back, judged within the attempts
      RC.healthy = R.adjustment.healthy_collision;
      RC.healthy_pair = RC.healthy.pair;
    }
    return R;
  }
  if (!R.adjustment.passive.settled) {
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
    return R;
  }
  R.lock_angle = R.adjustment.lock_angle;
  if (world->active() && R.adjustment.passive_collision_checked) {
    RC.passive = R.adjustment.passive_collision;  // judged within the attempts: clear
  } else if (world->active()) {
    // The passive stage moves the active and the passive joint only.
    const Series& S = R.adjustment.passive.series;
    const int a = R.adjustment.active;
    std::vector<Eigen::VectorXd> Q(S.t.size(), s.q_at_failure);
    for (size_t m = 0; m < S.t.size(); ++m) Q[m](a) = S.qa[m], Q[m](k) = S.qp[m];
    if (stage_collides(*world, "the passive-stage motion", S.t, Q, RC.passive, RC.passive_pair, R)) return R;
  }

  // 3. Healthy-joint stage: a planned motion to the chosen configuration, re-solved at the angle
  // the brake actually caught (within tol_q of the target), so the end-effector returns to T0.
  progress("healthy-joint stage", 0.0);
  // Judged within the attempts from this final configuration: that motion, already checked.
  const bool judged = R.adjustment.healthy_collision_checked && R.adjustment.healthy_collision.ok &&
                      R.adjustment.healthy_judged_from.size() == R.lock.best_q.size() &&
                      R.adjustment.healthy_judged_from == R.lock.best_q;
  if (judged)
    R.adjustment.final_q_source = std::string("study (") + to_string(lo.choose) + ")";
  else
    run_healthy_stage(robot, R.lock.best_q, std::string("study (") + to_string(lo.choose) + ")", ao, R.adjustment);
  if (!R.adjustment.healthy.refusal.empty()) {  // the motion cannot keep the limits
    R.status = 3;
    R.message = "adjustment: " + R.adjustment.healthy.refusal;
    R.stage_times.push_back({"healthy", sw.lap()});
    return R;
  }
  R.q_final = R.adjustment.q_final;
  const Frame Ff = fk(robot, R.q_final.data());
  const HealthyResult& H = R.adjustment.healthy;
  if (judged) {
    RC.healthy = R.adjustment.healthy_collision;
  } else if (world->active() && !H.t.empty()) {
    const int n = robot.n();
    std::vector<Eigen::VectorXd> Q;
    for (size_t m = 0; m < H.t.size(); ++m) Q.push_back(Eigen::Map<const Eigen::VectorXd>(&H.Q[m * n], n));
    if (stage_collides(*world, "the healthy-joint stage", H.t, Q, RC.healthy, RC.healthy_pair, R)) {
      R.stage_times.push_back({"healthy", sw.lap()});
      return R;
    }
  }
  R.stage_times.push_back({"healthy", sw.lap()});
  if (R.adjustment.status != 0) {
    R.status = R.adjustment.status;
    R.message = R.adjustment.message;
    return R;
  }
  if (topt.stop_after == StopAfter::Adjustment) return R;

  // 4. DWWIKP map with the fixed attitude of the pose at failure.
  MapOptions mo;
  mo.mode = parse_map_mode(s.map.mode);
  mo.samples = s.map.samples;
  mo.seed = s.seed;
  mo.cell = s.map.cell;
  if (s.map.box) {
    mo.has_box = true;
    mo.box_lo = s.map.box->head<3>();
    mo.box_hi = s.map.box->tail<3>();
  }
  mo.kappa_scale = s.map.kappa_scale == "linear" ? KappaScale::Linear : KappaScale::Log;
  mo.branch_max_step = s.map.branch_max_step;
  mo.branch_start_step = s.map.branch_start_step;
  mo.branch_start_attitude_step = s.map.branch_start_attitude_step;
  mo.branch_start_joint_step = s.map.branch_start_joint_step;
  mo.ik = iko;
  mo.memory_cap_bytes = budget;
  mo.progress = [&](const char* st, double f) { progress("map", f); (void)st; };
  // The branch map continues the branch the arm is on after stage 2, where the trajectories start.
  if (mo.mode == MapMode::FixedAttitudeBranch) mo.branch_start = R.q_final;
  mo.collision = world.get();
  R.map = build_dwwikp(robot, k, R.lock_angle, R.pose_at_failure.R, mo);
  if (!R.map.infeasible.empty()) {
    // The input is fine; the locked arm's branch cannot be mapped from where it is.
    R.status = 3;
    R.message = "map: " + R.map.infeasible;
    R.stage_times.push_back({"map", sw.lap()});
    return R;
  }
  R.stage_times.push_back({"map", sw.lap()});

  // 5–6. Planning and the joint trajectory, per task.
  const PlanMap pm{R.map.grid, R.map.ikpi.data()};
  JointSpaceContext jctx;
  jctx.robot = &robot, jctx.locked = k, jctx.q_start = R.q_final, jctx.attitude = Ff.R;
  jctx.collision = world->active() ? world.get() : nullptr;
  TrajectoryOptions to;
  to.ds = s.trajectory.ds, to.dt = s.trajectory.dt, to.path_tolerance = s.trajectory.path_tolerance;
  to.limits = R.limits;
  to.gravity = R.gravity;
  // The map stays in memory while the tasks are planned and timed: they share what it leaves.
  const double left = budget - double(R.map.grid.size()) * map_bytes_per_cell(mo.mode, robot.n());
  to.memory_cap_bytes = std::max(left, 1.0);
  double t_plan = 0, t_traj = 0;
  for (size_t ti = 0; ti < s.planning.tasks.size(); ++ti) {
    const ScenarioTask& st = s.planning.tasks[ti];
    progress("planning", double(ti) / s.planning.tasks.size());
    TaskResult T;
    T.name = st.name;
    T.start = st.start ? *st.start : R.pose_at_failure.p;
    T.goal = st.goal;
    PlanRequest req;
    req.start = T.start, req.goal = T.goal, req.r = s.planning.r, req.u_min = s.planning.u_min;
    // The joint-space planners start from the arm after stage 2 (tasks that start there).
    if (!st.start) req.joint = &jctx;
    req.seed = s.seed;
    req.memory_cap = std::max(left, 1.0);
    req.corner_cutting = s.planning.corner_cutting;
    // The exact start and goal on the branch the trajectory flies, before any search: a cell
    // centre the branch reaches does not make its point reachable within the joint limits.
    if (mo.mode == MapMode::FixedAttitudeBranch && !find_planner(s.planning.planner).spec.joint_space) {
      for (const auto& [what, p] : {std::make_pair("start", st.start), std::make_pair("goal", std::optional(T.goal))}) {
        if (!p || !T.message.empty()) continue;
        const std::string why = branch_reaches(robot, k, R.map, Ff.R, *p);
        if (!why.empty()) T.message = std::string("the ") + what + " is not reachable on the arm's IK branch within the "
                                      "joint limits (refused before the search): " + why;
      }
    }
    // A start or goal the degraded arm cannot use (outside the map, unreachable, below u_min) is
    // a finding about this failure, not a malformed file: plan() says so (infeasible) and the
    // task is infeasible. The summary then keeps no path of it (main and main_raw stay empty).
    // A path whose trajectory collides, or cannot be followed on the arm's IK branch, is planned
    // again around the cell the end-effector is in there (a fixed-attitude map keeps each cell's
    // best solution over every branch; the trajectory flies one branch, which can strike or
    // leave its limits where that solution does not), at most kMaxReplans times: a path found
    // is then one the arm flies, or the task says why not.
    constexpr int kMaxReplans = 8;
    std::vector<float> u_task;  // the map's IKPI with those cells made unreachable (first re-plan on)
    PlanMap pm_task = pm;
    for (int replan = 0;; ++replan) {
    req.reduce = false;
    PlanResult raw = T.message.empty() ? plan(s.planning.planner, pm_task, req) : PlanResult{};
    if (!T.message.empty()) {
      // refused before the search (above)
    } else if (!raw.infeasible.empty()) {
      T.message = raw.infeasible;
    } else {
      T.main_raw = std::move(raw);
      if (s.planning.reduce && T.main_raw.found) {
        req.reduce = true;
        T.main = plan(s.planning.planner, pm_task, req);
      } else {
        T.main = T.main_raw;
      }
      req.reduce = false;
      for (const auto& name : s.planning.compare_with) {
        if (replan > 0) break;  // the comparison is on the map as built
        PlanResult c = plan(name, pm, req);
        if (!c.infeasible.empty()) {  // a compared planner that honours u_min where the main one does not
          T.message = c.infeasible;
          break;
        }
        T.compare.push_back(std::move(c));
      }
    }
    t_plan += sw.lap();
    if (!T.message.empty()) {
      R.status = 3;
      R.message = "task '" + T.name + "': " + T.message;
    } else if (!T.main.found) {
      std::ostringstream m;
      m << "no path from start to goal above u_min = " << s.planning.u_min;
      if (!req.corner_cutting) {
        // Say whether the cells connect only through edges and corners they share with cells
        // that are not traversable (thin workspaces): the paper's geometry would pass there.
        PlanRequest cut = req;
        cut.corner_cutting = true, cut.joint = nullptr;
        {
          const PlanResult other = plan(s.planning.planner, pm_task, cut);
          if (other.found)
            m << " without corner cutting: the traversable cells between them meet only at edges and corners "
                 "shared with cells that are unreachable or below u_min (with planning.corner_cutting: true, "
                 "the paper's geometry, a path of " << other.length_m << " m exists, which the trajectory stage "
                 "then checks)";
        }
      }
      if (!T.replanned_around.empty())
        m << ", once the " << T.replanned_around.size() << " cell(s) where earlier paths' trajectories could not go "
          << "on are blocked (replanned_around)";
      T.message = m.str();
      R.status = 3;
      R.message = "task '" + T.name + "': " + T.message;
    } else if (topt.stop_after == StopAfter::Plan) {
      T.ok = true;  // a path; no trajectory asked for
    } else {
      progress("trajectory", double(ti) / s.planning.tasks.size());
      // The arm is where stage 2 left it (the pose at failure up to the controller's tolerance,
      // ee_position_error): the trajectory starts there, with that attitude, and joins the path.
      std::vector<Eigen::Vector3d> wp = T.main.waypoints;
      if (st.start) wp.insert(wp.begin(), R.pose_at_failure.p);  // reach the task's start first
      wp.front() = Ff.p;
      // A joint-space planner's path is what the arm flies (its end-effector does not hold the
      // attitude between start and goal); a Cartesian path is followed at the attitude.
      // Its corners are blended where the motion check certifies the blend (smaller blends,
      // then stops, where it does not).
      if (!T.main.joint_path.empty()) {
        TrajectoryOptions jo = to;
        for (double f : {0.5, 0.25, 0.125, 0.0}) {
          jo.corners = f > 0 && s.trajectory.corners == Corners::blend ? Corners::blend : Corners::stop;
          jo.blend_fraction = f > 0 ? f : 0.5;
          T.trajectory = joint_path_trajectory(robot, k, T.main.joint_path, T.goal, Ff.R, jo);
          if (!T.trajectory.corners_blended) break;
          if (T.trajectory.ok && (!world->active() || check_motion(*world, T.trajectory.t, T.trajectory.q).ok)) break;
        }
      } else {
        T.trajectory = joint_trajectory(robot, k, R.q_final, wp, Ff.R, to);
      }
      T.ok = T.trajectory.ok;
      // Around the end-effector's cell where the trajectory cannot go on (collision or branch),
      // when that is on the planned path (not on the way to a task's start) and the cell is
      // neither the start's nor the goal's; false: no re-plan.
      auto on_path = [&](const Eigen::Vector3d& at) {
        double d = INFINITY;
        const auto& W = T.main.waypoints;
        for (size_t i = 0; i + 1 < W.size(); ++i) {
          const Eigen::Vector3d u = W[i + 1] - W[i];
          const double f = u.squaredNorm() > 0 ? std::clamp((at - W[i]).dot(u) / u.squaredNorm(), 0.0, 1.0) : 0.0;
          d = std::min(d, (W[i] + f * u - at).norm());
        }
        return d <= std::max(2 * to.path_tolerance, 0.1 * R.map.grid.cell);
      };
      auto replan_around = [&](const Eigen::Vector3d& at) {
        Index3 c, cs, cg;
        if (!T.main.joint_path.empty() || replan >= kMaxReplans || !on_path(at) || !R.map.grid.locate(at, c) ||
            !R.map.grid.locate(T.start, cs) || !R.map.grid.locate(T.goal, cg) || c == cs || c == cg ||
            std::isnan(pm_task.u[R.map.grid.flat(c)]))
          return false;
        if (u_task.empty()) u_task = R.map.ikpi, pm_task.u = u_task.data();
        u_task[R.map.grid.flat(c)] = NAN;
        std::ostringstream m;
        m << "cell [" << c[0] << ", " << c[1] << ", " << c[2] << "] (end-effector at [" << at.x() << ", " << at.y()
          << ", " << at.z() << "] m): " << T.trajectory.message;
        T.replanned_around.push_back(m.str());
        T.collision = MotionCheck{}, T.collision_pair.clear();
        t_traj += sw.lap();
        return true;
      };
      if (!T.ok && T.trajectory.unfollowed_at.allFinite() && replan_around(T.trajectory.unfollowed_at)) continue;
      if (T.ok && world->active()) {
        T.collision = check_motion(*world, T.trajectory.t, T.trajectory.q);
        if (!T.collision.ok) {
          T.ok = false;
          T.collision_pair = world->describe(T.collision.contact);
          T.trajectory.message = "trajectory: " + motion_message(*world, T.collision);
          if (replan_around(fk(robot, T.collision.q.data()).p)) continue;
        }
      }
      if (!T.ok) {
        T.message = T.trajectory.message;
        if (!T.replanned_around.empty())
          T.message += " (after " + std::to_string(T.replanned_around.size()) + " re-plan(s) around the cells where "
                       "earlier paths' trajectories could not go on: replanned_around)";
        R.status = 3;
        R.message = "task '" + T.name + "': " + T.message;
      }
      t_traj += sw.lap();
    }
    break;
    }
    R.tasks.push_back(std::move(T));
  }
  R.stage_times.push_back({"planning", t_plan});
  R.stage_times.push_back({"trajectory", t_traj});
  progress("done", 1.0);
  return R;
}

}  // namespace

}  // namespace freeswing
