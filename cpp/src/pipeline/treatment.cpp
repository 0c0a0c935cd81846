#include "freeswing/pipeline/treatment.hpp"

#include <algorithm>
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
#include "stages.hpp"

namespace freeswing {

namespace {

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

}  // namespace

namespace stages {

std::string motion_message(const CollisionWorld& w, const MotionCheck& m) {
  std::ostringstream o;
  o << "collides at t = " << m.time << " s: " << w.describe(m.contact);
  return o.str();
}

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

}  // namespace stages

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

namespace {

// The checks before any stage's work, on the run's robot (check_scenario, treat's set-up).
void check_inputs(const Scenario& s, const TreatmentOptions& topt, const Robot& robot) {
  const int k = robot.joint_index(s.failed_joint, s.path + ": field 'failed_joint'");
  if (s.q_at_failure.size() != robot.n())
    throw InputError(s.path + ": field 'q_at_failure_deg': expected " + std::to_string(robot.n()) +
                     " angles for robot '" + robot.name() + "', got " + std::to_string(s.q_at_failure.size()));
  for (int i = 0; i < robot.n(); ++i)
    if (!within_limits(robot.joints()[i], s.q_at_failure(i)))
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

}  // namespace

void check_scenario(const Scenario& s, const TreatmentOptions& topt) {
  check_inputs(s, topt, Robot::from_file(s.robot_path, s.robot_chain));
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

using namespace stages;

// The set-up: the robot (loaded once for the run), every input check on it, the failed joint,
// and what every stage reads of the scenario (the pose at failure, the motion limits, gravity,
// the healthy-joint stage's bound).
Arm set_up(const Scenario& s, const TreatmentOptions& topt, TreatmentResult& R) {
  Arm arm{Robot::from_file(s.robot_path, s.robot_chain), 0};
  const Robot& robot = arm.robot;
  check_inputs(s, topt, robot);  // every input check before any stage's work
  R.scenario = s;
  R.robot_name = robot.name();
  R.reach = arm_reach(robot);
  const int k = robot.joint_index(s.failed_joint, s.path + ": field 'failed_joint'");
  arm.k = k;
  R.failed = k;
  R.pose_at_failure = fk(robot, s.q_at_failure.data());
  R.limits = motion_limits(robot, s.limits, s.path + ": field 'limits'");
  R.gravity = s.gravity ? *s.gravity : Eigen::Vector3d::Zero();
  R.max_ee_excursion = s.adjustment.max_ee_excursion_m ? *s.adjustment.max_ee_excursion_m : INFINITY;
  return arm;
}

// Collisions: the world of the robot's shapes and the scenario's obstacles, said in
// R.collision; false when the configuration at failure already collides.
std::unique_ptr<CollisionWorld> collision_stage(const Scenario& s, const Arm& arm, TreatmentResult& R) {
  std::unique_ptr<CollisionWorld> world = collision_world(s, arm.robot);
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
    }
  }
  return world;
}

// The reduced model first: it says whether the passive joint can be driven at all. With it, the
// options every adjustment attempt starts from.
Dynamics reduced_model_stage(const Scenario& s, const Arm& arm, const CollisionWorld& world, TreatmentResult& R) {
  const Robot& robot = arm.robot;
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
  ao.collision = world.active() ? &world : nullptr;  // a colliding motion refuses its attempt
  ReducedModel model = adjustment_model(robot, arm.k, s.q_at_failure, s.dq_at_failure, ao);
  R.active_joint = robot.joints()[model.active_joint()].name;
  R.axis_relation = to_string(model.axis_relation());
  const double mu = friction_for(model, po);
  check_passive_options(po);
  return Dynamics{std::move(ao), std::move(model), mu};
}

// The lock-angle study's options from the scenario; the reachable bands on demand, when the
// study's set B is not empty.
void study_options(Run& run, const Arm& arm, const CollisionWorld& world, Dynamics& dyn, Study& study,
                   TreatmentResult& R) {
  const Scenario& s = run.s;
  LockAngleOptions& lo = study.lo;
  lo.reachable_bands_on_demand = [&run, &arm, &dyn, &R] { return band_union(dyn.reachable(run, arm, R)); };
  lo.step = s.lock_angle.step;
  if (s.lock_angle.range) lo.has_range = true, lo.range_lo = s.lock_angle.range->first, lo.range_hi = s.lock_angle.range->second;
  lo.threshold_rule = s.lock_angle.absolute_thresholds ? ThresholdRule::Absolute : s.lock_angle.threshold_rule;
  lo.top_fraction = s.lock_angle.top_fraction, lo.relative_margin = s.lock_angle.margin;
  lo.limits = R.limits;  // the time to reach a configuration within the run's limits
  lo.w_min = s.lock_angle.w_min, lo.kappa_max = s.lock_angle.kappa_max, lo.s_min = s.lock_angle.s_min;
  lo.samples = s.lock_angle.samples, lo.seeds = s.lock_angle.seeds, lo.seed = s.seed;
  lo.cell = s.lock_angle.cell, lo.char_length = s.lock_angle.characteristic_length;
  lo.choose = parse_choose_rule(run.topt.choose.empty() ? s.lock_angle.choose : run.topt.choose);
  lo.converge = s.lock_angle.converge;
  IkOptions& iko = study.iko;
  if (s.ik.multistart_seeds > 0) iko.multistart_seeds = s.ik.multistart_seeds;
  if (s.ik.sweep_samples > 0) iko.sweep_samples = s.ik.sweep_samples;
  lo.ik = iko;
  lo.memory_cap_bytes = run.topt.memory_budget_bytes;
  lo.progress = [&run](const char* st, double f) { run.progress("lock angle", f); (void)st; };
  lo.collision = &world;  // a colliding configuration is never chosen
}

// A cyclic joint's angle does not enter the reduced model (docs/method.md §4): rest to rest it
// coasts to one angle whatever moves, so only braking it in motion moves it. The study sweeps
// the band the healthy joints can bring it to that way (the hull of their union, its gaps
// marked unreachable); without bands, the natural rest angle is the only lock angle. False
// when that angle is outside the joint's limits.
bool cyclic_sweep(const Run& run, const Arm& arm, Dynamics& dyn, Study& study, TreatmentResult& R) {
  LockAngleOptions& lo = study.lo;
  AngleIntervals& cyclic_band = study.cyclic_band;
  // The band sets the sweep itself: needed now, whatever the study finds.
  lo.reachable_bands = band_union(dyn.reachable(run, arm, R));
  lo.reachable_bands_on_demand = nullptr;
  const Joint& J = arm.robot.joints()[arm.k];
  for (auto [a, b] : lo.reachable_bands) {
    a = std::max(a, J.lower), b = std::min(b, J.upper);
    if (a <= b) cyclic_band.emplace_back(a, b);
  }
  const double rest0 = natural_rest_angle(dyn.model, dyn.mu);
  study.rest_angle = rest0;
  std::ostringstream m;
  m.precision(6);
  if (cyclic_band.empty()) {
    double rest = rest0;
    if (rest > J.upper || rest < J.lower) rest = std::remainder(rest, 2 * M_PI);
    m << R.active_joint << " cannot drive " << J.name
      << " (nothing in the reduced model depends on its angle): it coasts to rest at " << rest * kDegPerRad
      << " deg, the only possible lock angle";
    if (!dyn.bands.empty()) m << " (no healthy joint can move it braked in motion within its limits)";
    R.lock_note = m.str();
    if (rest < J.lower || rest > J.upper) {
      R.status = 3;
      R.message = "adjustment: " + R.lock_note + ", outside the joint's limits";
      return false;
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
  return true;
}

// 1. The lock-angle study. The lock angles each healthy joint can bring the passive joint to
// rest at (summary.json's reachable_bands): the study marks the angles outside all of them, and
// its default choice passes them over while a reachable angle ties (docs/lock_angle.md).
// Computed on demand, when the study's set B is not empty: a study that ends there (most rows of
// a mission atlas) does not pay for the dynamics simulations.
bool lock_angle_stage(Run& run, const Arm& arm, const CollisionWorld& world, Dynamics& dyn, Study& study,
                      TreatmentResult& R) {
  const Scenario& s = run.s;
  LockAngleOptions& lo = study.lo;
  study_options(run, arm, world, dyn, study, R);
  study.cyclic = passive_is_cyclic(dyn.model);
  study.rest_angle = s.q_at_failure(arm.k);
  if (study.cyclic && !cyclic_sweep(run, arm, dyn, study, R)) return false;
  R.lock = lock_angle_study(arm.robot, arm.k, R.pose_at_failure, s.q_at_failure, lo);
  if (study.cyclic && !R.lock.ok && R.lock.set_a_count > 0 && R.lock.set_b_count == 0 && std::isfinite(lo.w_min)) {
    // No configuration within the band passes the thresholds: waive them there, as for the one
    // rest angle (the study then ranks set A within the band by the rule; the note says so).
    const std::string why = R.lock.message;
    lo.threshold_rule = ThresholdRule::Absolute;
    lo.w_min = -INFINITY, lo.kappa_max = INFINITY, lo.s_min = -INFINITY;
    R.lock = lock_angle_study(arm.robot, arm.k, R.pose_at_failure, s.q_at_failure, lo);
    R.lock_note += "; thresholds waived within the band (" + why + ")";
  }
  R.stage_times.push_back({"lock_angle", run.sw.lap()});
  if (!R.lock.ok) {
    R.status = 3;
    R.message = R.lock.message + (R.lock_note.empty() ? "" : " (" + R.lock_note + ")");
    return false;
  }
  R.unrestricted_best_angle = R.lock.best_angle;
  // The bands the study used (it asked for them: its set B is not empty), for the re-choices below.
  lo.reachable_bands = band_union(dyn.reachable(run, arm, R));
  lo.reachable_bands_on_demand = nullptr;
  return true;
}

// 3. Healthy-joint stage: a planned motion to the chosen configuration, re-solved at the angle
// the brake actually caught (within tol_q of the target), so the end-effector returns to T0.
bool healthy_stage(Run& run, const Arm& arm, const CollisionWorld& world, const Dynamics& dyn, const Study& study,
                   TreatmentResult& R) {
  const Robot& robot = arm.robot;
  auto& RC = R.collision;
  run.progress("healthy-joint stage", 0.0);
  // Judged within the attempts from this final configuration: that motion, already checked
  // (against the collision world, and the brake's holding torque where one is given).
  const bool judged = (world.active() ? R.adjustment.healthy_collision_checked && R.adjustment.healthy_collision.ok
                                      : R.adjustment.healthy_judged_from.size() > 0) &&
                      R.adjustment.healthy_judged_from.size() == R.lock.best_q.size() &&
                      R.adjustment.healthy_judged_from == R.lock.best_q;
  if (judged)
    R.adjustment.final_q_source = std::string("study (") + to_string(study.lo.choose) + ")";
  else
    run_healthy_stage(robot, R.lock.best_q, std::string("study (") + to_string(study.lo.choose) + ")", dyn.ao,
                      R.adjustment);
  if (!R.adjustment.healthy.refusal.empty()) {  // the motion cannot keep the limits
    R.status = 3;
    R.message = "adjustment: " + R.adjustment.healthy.refusal;
    R.stage_times.push_back({"healthy", run.sw.lap()});
    return false;
  }
  R.q_final = R.adjustment.q_final;
  const HealthyResult& H = R.adjustment.healthy;
  if (judged && world.active()) {
    RC.healthy = R.adjustment.healthy_collision;
  } else if (world.active() && !H.t.empty()) {
    const int n = robot.n();
    std::vector<Eigen::VectorXd> Q;
    for (size_t m = 0; m < H.t.size(); ++m) Q.push_back(Eigen::Map<const Eigen::VectorXd>(&H.Q[m * n], n));
    if (stage_collides(world, "the healthy-joint stage", H.t, Q, RC.healthy, RC.healthy_pair, R)) {
      R.stage_times.push_back({"healthy", run.sw.lap()});
      return false;
    }
  }
  R.stage_times.push_back({"healthy", run.sw.lap()});
  if (R.adjustment.status != 0) {
    R.status = R.adjustment.status;
    R.message = R.adjustment.message;
    return false;
  }
  return true;
}

// 4. DWWIKP map with the fixed attitude of the pose at failure.
bool map_stage(Run& run, const Arm& arm, const CollisionWorld& world, const Study& study, TreatmentResult& R) {
  const Scenario& s = run.s;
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
  mo.ik = study.iko;
  mo.memory_cap_bytes = run.topt.memory_budget_bytes;
  mo.progress = [&run](const char* st, double f) { run.progress("map", f); (void)st; };
  // The branch map continues the branch the arm is on after stage 2, where the trajectories start.
  if (mo.mode == MapMode::FixedAttitudeBranch) mo.branch_start = R.q_final;
  mo.collision = &world;
  R.map = build_dwwikp(arm.robot, arm.k, R.lock_angle, R.pose_at_failure.R, mo);
  if (!R.map.infeasible.empty()) {
    // The input is fine; the locked arm's branch cannot be mapped from where it is.
    R.status = 3;
    R.message = "map: " + R.map.infeasible;
    R.stage_times.push_back({"map", run.sw.lap()});
    return false;
  }
  R.stage_times.push_back({"map", run.sw.lap()});
  return true;
}

// The stages in order, each after the one before it succeeded, up to topt.stop_after.
TreatmentResult run_stages(const Scenario& s, const TreatmentOptions& topt) {
  TreatmentResult R;
  const Arm arm = set_up(s, topt, R);
  Run run{s, topt, {}};  // the stage times from here: the input checks are not a stage's
  const std::unique_ptr<const CollisionWorld> world = collision_stage(s, arm, R);
  if (R.status != 0) return R;
  Dynamics dyn = reduced_model_stage(s, arm, *world, R);
  Study study;
  if (!lock_angle_stage(run, arm, *world, dyn, study, R)) return R;
  if (topt.stop_after == StopAfter::Study) return R;
  if (!adjustment_stage(run, arm, *world, dyn, study, R)) return R;
  if (!healthy_stage(run, arm, *world, dyn, study, R)) return R;
  if (topt.stop_after == StopAfter::Adjustment) return R;
  if (!map_stage(run, arm, *world, study, R)) return R;
  task_stage(run, arm, *world, R);
  run.progress("done", 1.0);
  return R;
}

}  // namespace

const std::vector<ActiveJointBand>& stages::Dynamics::reachable(const Run& run, const Arm& arm, TreatmentResult& R) {
  if (!bands_done && ao.band_samples > 0)
    bands = reachable_bands(arm.robot, arm.k, run.s.q_at_failure, run.s.dq_at_failure, ao.gravity, ao.passive, R.limits,
                            ao.band_samples);
  bands_done = true;
  R.adjustment.bands = bands;  // in summary.json whatever decides the row
  return bands;
}

}  // namespace freeswing
