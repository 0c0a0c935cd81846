#include "freeswing/pipeline/treatment.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include "freeswing/core/arm_scale.hpp"
#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/core/units.hpp"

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
  double cells = 1;
  std::string what;
  if (s.map.box) {
    for (int a = 0; a < 3; ++a) cells *= std::ceil(((*s.map.box)(a + 3) - (*s.map.box)(a)) / s.map.cell);
    what = "the cells of map.box";
  } else {
    double reach = 0;
    for (int i = 0; i < robot.n(); ++i) reach += robot.after(i).translation().norm();
    cells = std::pow(std::ceil(2 * reach / s.map.cell) + 2, 3);
    what = "the cells of the arm's reach cube (give map.box to bound it)";
  }
  try {
    caps::check_count(cells, caps::kGridCells, "map.cell", what);
    caps::check_count(cells * per_cell, budget, "map.cell", "the map's memory in bytes for " + what);
  } catch (const InputError& e) {
    throw InputError(s.path + ": " + e.what());
  }
}

// "at t = 12.3 s: link L3 and obstacle 'truss'" for a motion that collides.
std::string motion_message(const CollisionWorld& w, const MotionCheck& m) {
  std::ostringstream o;
  o << "collides at t = " << m.time << " s: " << w.describe(m.contact);
  return o.str();
}

}  // namespace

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
  try {
    const Eigen::Vector3d gravity = s.adjustment.gravity ? Eigen::Vector3d(0, 0, -9.81) : Eigen::Vector3d::Zero();
    ReducedModel model(robot, k, s.q_at_failure, ActiveSide::Front, gravity, s.dq_at_failure);
  } catch (const InputError& e) {
    throw InputError(s.path + ": " + e.what());
  }
}

TreatmentResult treat(const Scenario& s, const TreatmentOptions& topt) {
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
  const double budget = topt.memory_budget_bytes;

  // Collisions: the world of the robot's shapes and the scenario's obstacles.
  std::unique_ptr<CollisionWorld> world;
  try {
    world = std::make_unique<CollisionWorld>(robot, s.obstacles, s.collision);
  } catch (const InputError& e) {
    throw InputError(s.path + ": " + e.what());
  }
  auto& RC = R.collision;
  RC.active = world->active();
  RC.obstacles = s.obstacles;
  RC.clearance = world->clearance();
  for (auto [a, b] : world->self_pairs()) RC.self_pairs.emplace_back(world->body_name(a), world->body_name(b));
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
  {
    Contact c;
    if (world->active() && CollisionQuery(*world).collides(s.q_at_failure.data(), &c)) {
      RC.at_failure = true;
      RC.at_failure_pair = world->describe(c);
      R.status = 3;
      R.message = "the configuration at failure already collides: " + RC.at_failure_pair;
      return R;
    }
  }

  // The reduced model first: it says whether the passive joint can be driven at all.
  const Eigen::Vector3d gravity = s.adjustment.gravity ? Eigen::Vector3d(0, 0, -9.81) : Eigen::Vector3d::Zero();
  ReducedModel model(robot, k, s.q_at_failure, ActiveSide::Front, gravity, s.dq_at_failure);
  R.active_joint = robot.joints()[model.active_joint()].name;
  R.axis_relation = to_string(model.axis_relation());
  PassiveOptions po;
  po.controller = s.adjustment.controller;
  if (s.adjustment.omega_n) po.gains.omega_n = *s.adjustment.omega_n;
  if (s.adjustment.zeta) po.gains.zeta = *s.adjustment.zeta;
  if (s.adjustment.friction) po.friction = *s.adjustment.friction;
  po.dt = s.adjustment.dt;
  po.t_max = s.adjustment.t_max;
  R.passive_options = po;
  const double mu = friction_for(model, po);

  // 1. Lock-angle study.
  LockAngleOptions lo;
  lo.step = s.lock_angle.step;
  if (s.lock_angle.range) lo.has_range = true, lo.range_lo = s.lock_angle.range->first, lo.range_hi = s.lock_angle.range->second;
  lo.threshold_rule = s.lock_angle.absolute_thresholds ? ThresholdRule::Absolute : ThresholdRule::TopFraction;
  lo.top_fraction = s.lock_angle.top_fraction;
  lo.w_min = s.lock_angle.w_min, lo.kappa_max = s.lock_angle.kappa_max, lo.s_min = s.lock_angle.s_min;
  lo.samples = s.lock_angle.samples, lo.seeds = s.lock_angle.seeds, lo.seed = s.seed;
  lo.cell = s.lock_angle.cell, lo.char_length = s.lock_angle.characteristic_length;
  lo.converge = s.lock_angle.converge;
  IkOptions iko;
  if (s.ik.multistart_seeds > 0) iko.multistart_seeds = s.ik.multistart_seeds;
  if (s.ik.sweep_samples > 0) iko.sweep_samples = s.ik.sweep_samples;
  lo.ik = iko;
  lo.memory_cap_bytes = budget;
  lo.progress = [&](const char* st, double f) { progress("lock angle", f); (void)st; };
  if (passive_is_cyclic(model)) {
    // No neighbour can move this joint (docs/method.md §4's model does not depend on its angle): it coasts
    // to rest at one angle whatever the active joint does, so that is the only lock angle.
    const Joint& J = robot.joints()[k];
    double rest = natural_rest_angle(model, mu);
    if (rest > J.upper || rest < J.lower) rest = std::remainder(rest, 2 * M_PI);
    std::ostringstream m;
    m << R.active_joint << " cannot drive " << robot.joints()[k].name
      << " (nothing in the reduced model depends on its angle): it coasts to rest at "
      << rest * kDegPerRad << " deg, the only possible lock angle";
    R.lock_note = m.str();
    if (rest < J.lower || rest > J.upper) {
      R.status = 3;
      R.message = "adjustment: " + R.lock_note + ", outside the joint's limits";
      return R;
    }
    lo.has_range = true, lo.range_lo = rest, lo.range_hi = rest;
    // With one possible angle the thresholds cannot select anything: keep every configuration
    // there (set B = set A) and let the IKPI pick; the summary carries the indices.
    lo.threshold_rule = ThresholdRule::Absolute;
    lo.w_min = -INFINITY, lo.kappa_max = INFINITY, lo.s_min = -INFINITY;
    R.lock_note += "; thresholds waived (one possible angle), configuration chosen by IKPI";
  }
  R.lock = lock_angle_study(robot, k, R.pose_at_failure, s.q_at_failure, lo);
  R.stage_times.push_back({"lock_angle", sw.lap()});
  if (!R.lock.ok) {
    R.status = 3;
    R.message = R.lock.message + (R.lock_note.empty() ? "" : " (" + R.lock_note + ")");
    return R;
  }
  R.unrestricted_best_angle = R.lock.best_angle;

  // 2. Underactuated adjustment of the passive joint through its active neighbour. If the
  // controller cannot reach the study's angle, re-choose among the angles it can reach (set C
  // within the passive joint's reachable settling range) and try once more.
  progress("underactuated adjustment", 0.0);
  auto attempt = [&]() -> bool {
    try {
      R.passive = adjust_passive(model, R.lock.best_angle, po);
      return true;
    } catch (const InputError& e) {
      R.message = std::string("adjustment: ") + e.what();
      return false;
    }
  };
  bool adjusted = attempt();
  if (!adjusted && po.controller == "pd-shooting" && !passive_is_cyclic(model)) {
    double rlo = INFINITY, rhi = -INFINITY;
    const Joint& A = robot.joints()[model.active_joint()];
    for (int i = 0; i <= 48; ++i) {
      const double qa = model.qa0() - M_PI + i * (2 * M_PI / 48);
      if (qa < A.lower || qa > A.upper) continue;
      bool left = false;
      const double th = settling_angle(model, qa, po, mu, &left);
      if (std::isfinite(th) && !left) rlo = std::min(rlo, th), rhi = std::max(rhi, th);
    }
    const double margin = 0.5 * kRadPerDeg;
    const Joint& P = robot.joints()[k];
    const double alo = std::max(P.lower, rlo + margin), ahi = std::min(P.upper, rhi - margin);
    bool rechosen = alo <= ahi && choose_lock_angle(robot, R.lock, s.q_at_failure, lo, alo, ahi);
    std::string how = "locked at the best reachable angle of set C";
    if (!rechosen && alo <= ahi && lo.threshold_rule == ThresholdRule::TopFraction) {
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
      std::ostringstream m;
      m << "the study's best angle " << R.unrestricted_best_angle * kDegPerRad
        << " deg cannot be reached by " << po.controller << " (the passive joint settles only within ["
        << rlo * kDegPerRad << ", " << rhi * kDegPerRad << "] deg); " << how;
      R.lock_note = m.str();
      R.message.clear();
      adjusted = attempt();
    }
  }
  if (!adjusted) {
    R.status = 3;
    R.stage_times.push_back({"underactuated", sw.lap()});
    return R;
  }
  R.stage_times.push_back({"underactuated", sw.lap()});
  if (!R.passive.settled) {
    R.status = 3;
    std::ostringstream m;
    m << "adjustment: the passive joint " << robot.joints()[k].name << " did not settle at the target "
      << R.lock.best_angle * kDegPerRad << " deg within t_max = " << po.t_max << " s (it ended at "
      << R.passive.passive_final * kDegPerRad << " deg)";
    if (gravity.norm() > 0) {
      // On the ground the unactuated joint hangs: gravity, not coasting, decides where it rests.
      double peak = 0;
      for (int i = 0; i < 72; ++i)
        peak = std::max(peak, std::abs(model.gravity_torque(R.passive.active_final, i * M_PI / 36)(1)));
      m << ". With gravity the passive joint is pulled toward the angle where its link hangs "
           "(gravity torque about its axis up to "
        << peak << " N m, torque at the target "
        << model.gravity_torque(R.passive.active_final, R.lock.best_angle)(1)
        << " N m): the treatment can lock it only at a rest angle of gravity for some set-point of "
           "the active joint, not at an angle chosen for the workspace; run the scenario in orbit "
           "(adjustment.gravity: false) for the planned lock angle (docs/defaults.md, on the ground)";
    }
    R.message = m.str();
    return R;
  }
  R.lock_angle = R.passive.passive_final;
  if (world->active()) {
    // The passive stage moves the active and the passive joint only.
    const Series& S = R.passive.series;
    std::vector<Eigen::VectorXd> Q(S.t.size(), s.q_at_failure);
    for (size_t m = 0; m < S.t.size(); ++m) Q[m](model.active_joint()) = S.qa[m], Q[m](k) = S.qp[m];
    RC.passive = check_motion(*world, S.t, Q);
    if (!RC.passive.ok) {  // reported: the motion after the failure is not a planned one
      RC.passive_pair = world->describe(RC.passive.contact);
      RC.warnings.push_back("the passive-stage motion " + motion_message(*world, RC.passive));
    }
  }

  // 3. Healthy-joint stage: drive to the study's configuration, re-solved at the angle the
  // brake actually caught (within tol_q of the target), so the end-effector returns to T0.
  progress("healthy-joint stage", 0.0);
  Eigen::VectorXd q1 = s.q_at_failure;
  q1(model.active_joint()) = R.passive.active_final;
  q1(k) = R.lock_angle;
  Eigen::VectorXd target = R.lock.best_q;
  target(k) = R.lock_angle;
  if (!track_pose(robot, k, target, R.pose_at_failure.p, R.pose_at_failure.R, 1e-12))
    target = R.lock.best_q, target(k) = R.lock_angle;
  HealthyOptions ho;
  ho.gains = po.gains;
  ho.dt = po.dt;
  ho.t_max = po.t_max;
  ho.gravity = gravity;
  R.healthy = adjust_healthy(robot, k, R.lock_angle, q1, target, ho);
  R.q_final = R.healthy.q_reached;
  R.stage2_final_error = R.healthy.final_error;
  const Frame Ff = fk(robot, R.q_final.data());
  R.ee_position_error = (Ff.p - R.pose_at_failure.p).norm();
  R.ee_attitude_error = rotation_error(Ff.R, R.pose_at_failure.R).norm();
  if (world->active() && !R.healthy.t.empty()) {
    const int n = robot.n();
    std::vector<Eigen::VectorXd> Q;
    for (size_t m = 0; m < R.healthy.t.size(); ++m) Q.push_back(Eigen::Map<const Eigen::VectorXd>(&R.healthy.Q[m * n], n));
    RC.healthy = check_motion(*world, R.healthy.t, Q);
    if (!RC.healthy.ok) {
      RC.healthy_pair = world->describe(RC.healthy.contact);
      RC.warnings.push_back("the healthy-joint stage " + motion_message(*world, RC.healthy));
    }
  }
  R.stage_times.push_back({"healthy", sw.lap()});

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
  try {
    R.map = build_dwwikp(robot, k, R.lock_angle, R.pose_at_failure.R, mo);
  } catch (const InfeasibleError& e) {
    // The input is fine; the locked arm's branch cannot be mapped from where it is.
    R.status = 3;
    R.message = std::string("map: ") + e.what();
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
    try {
      req.reduce = false;
      T.main_raw = plan(s.planning.planner, pm, req);
      if (s.planning.reduce && T.main_raw.found) {
        req.reduce = true;
        T.main = plan(s.planning.planner, pm, req);
      } else {
        T.main = T.main_raw;
      }
      req.reduce = false;
      for (const auto& name : s.planning.compare_with) T.compare.push_back(plan(name, pm, req));
    } catch (const InputError& e) {
      // A start or goal the degraded arm cannot use (outside the map, unreachable, below
      // u_min) is a finding about this failure, not a malformed file: the task is infeasible.
      T.message = e.what();
    }
    t_plan += sw.lap();
    if (!T.message.empty()) {
      R.status = 3;
      R.message = "task '" + T.name + "': " + T.message;
    } else if (!T.main.found) {
      T.message = "no path from start to goal above u_min = " + std::to_string(s.planning.u_min);
      R.status = 3;
      R.message = "task '" + T.name + "': " + T.message;
    } else {
      progress("trajectory", double(ti) / s.planning.tasks.size());
      // The arm is where stage 2 left it (the pose at failure up to the controller's tolerance,
      // ee_position_error): the trajectory starts there, with that attitude, and joins the path.
      std::vector<Eigen::Vector3d> wp = T.main.waypoints;
      if (st.start) wp.insert(wp.begin(), R.pose_at_failure.p);  // reach the task's start first
      wp.front() = Ff.p;
      T.trajectory = joint_trajectory(robot, k, R.q_final, wp, Ff.R, to);
      T.ok = T.trajectory.ok;
      if (T.ok && world->active()) {
        T.collision = check_motion(*world, T.trajectory.t, T.trajectory.q);
        if (!T.collision.ok) {
          T.ok = false;
          T.collision_pair = world->describe(T.collision.contact);
          T.trajectory.message = "trajectory: " + motion_message(*world, T.collision);
        }
      }
      if (!T.ok) {
        T.message = T.trajectory.message;
        R.status = 3;
        R.message = "task '" + T.name + "': " + T.message;
      }
      t_traj += sw.lap();
    }
    R.tasks.push_back(std::move(T));
  }
  R.stage_times.push_back({"planning", t_plan});
  R.stage_times.push_back({"trajectory", t_traj});
  progress("done", 1.0);
  return R;
}

}  // namespace freeswing
