// 5–6. Planning and the joint trajectory of every task of a treatment (stages.hpp): the main
// planner's path on the map, its reduction and the comparison planners, then the trajectory the
// arm flies along it, planned again around a cell the trajectory cannot go on from.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "freeswing/dwwikp/dwwikp_branch.hpp"
#include "stages.hpp"

namespace freeswing::stages {

namespace {

// What every task's planning and trajectory share: the map as the planners read it, the arm
// after stage 3, the time law, and the memory the map leaves.
struct Tasks {
  Run& run;
  const Robot& robot;
  int k;
  const CollisionWorld& world;
  TreatmentResult& R;
  MapMode mode;
  Frame Ff;  // the end-effector after the healthy-joint stage
  PlanMap pm;
  JointSpaceContext jctx;
  TrajectoryOptions to;
  double left;  // bytes
  double t_plan = 0, t_traj = 0;
};

Tasks task_context(Run& run, const Arm& arm, const CollisionWorld& world, TreatmentResult& R) {
  const Scenario& s = run.s;
  const Robot& robot = arm.robot;
  const MapMode mode = parse_map_mode(s.map.mode);
  const Frame Ff = fk(robot, R.q_final.data());
  const PlanMap pm{R.map.grid, R.map.ikpi.data()};
  JointSpaceContext jctx;
  jctx.robot = &robot, jctx.locked = arm.k, jctx.q_start = R.q_final, jctx.attitude = Ff.R;
  jctx.collision = world.active() ? &world : nullptr;
  TrajectoryOptions to;
  to.ds = s.trajectory.ds, to.dt = s.trajectory.dt, to.path_tolerance = s.trajectory.path_tolerance;
  to.limits = R.limits;
  to.gravity = R.gravity;
  // The map stays in memory while the tasks are planned and timed: they share what it leaves.
  const double left = run.topt.memory_budget_bytes - double(R.map.grid.size()) * map_bytes_per_cell(mode, robot.n());
  to.memory_cap_bytes = std::max(left, 1.0);
  return Tasks{run, robot, arm.k, world, R, mode, Ff, pm, jctx, to, left};
}

// One task: planned, then flown; planned again around a cell where its trajectory cannot go on.
class TaskRun {
 public:
  TaskRun(Tasks& c, size_t ti);
  TaskResult run();

 private:
  void refuse_unreachable_ends();
  void plan_once(int replan);
  void no_path();
  void fly_path();
  bool fly(int replan);
  bool on_path(const Eigen::Vector3d& at) const;
  bool replan_around(const Eigen::Vector3d& at, int replan);

  // A path whose trajectory collides, or cannot be followed on the arm's IK branch, is planned
  // again around the cell the end-effector is in there (a fixed-attitude map keeps each cell's
  // best solution over every branch; the trajectory flies one branch, which can strike or
  // leave its limits where that solution does not), at most kMaxReplans times: a path found
  // is then one the arm flies, or the task says why not.
  static constexpr int kMaxReplans = 8;
  Tasks& c;
  const Scenario& s;
  TreatmentResult& R;
  const size_t ti;
  const ScenarioTask& st;
  TaskResult T;
  PlanRequest req;
  std::vector<float> u_task;  // the map's IKPI with those cells made unreachable (first re-plan on)
  PlanMap pm_task;
};

TaskRun::TaskRun(Tasks& c, size_t ti)
    : c(c), s(c.run.s), R(c.R), ti(ti), st(c.run.s.planning.tasks[ti]), pm_task(c.pm) {
  T.name = st.name;
  T.start = st.start ? *st.start : R.pose_at_failure.p;
  T.goal = st.goal;
  req.start = T.start, req.goal = T.goal, req.r = s.planning.r, req.u_min = s.planning.u_min;
  // The joint-space planners start from the arm after stage 2 (tasks that start there).
  if (!st.start) req.joint = &c.jctx;
  req.seed = s.seed;
  req.memory_cap = std::max(c.left, 1.0);
  req.corner_cutting = s.planning.corner_cutting;
}

// A start or goal the degraded arm cannot use (outside the map, unreachable, below u_min) is
// a finding about this failure, not a malformed file: plan() says so (infeasible) and the
// task is infeasible. The summary then keeps no path of it (main and main_raw stay empty).
TaskResult TaskRun::run() {
  c.run.progress("planning", double(ti) / s.planning.tasks.size());
  refuse_unreachable_ends();
  for (int replan = 0;; ++replan) {
    plan_once(replan);
    if (!T.message.empty()) {
      R.status = 3;
      R.message = "task '" + T.name + "': " + T.message;
    } else if (!T.main.found) {
      no_path();
    } else if (c.run.topt.stop_after == StopAfter::Plan) {
      T.ok = true;  // a path; no trajectory asked for
    } else if (fly(replan)) {
      continue;
    }
    break;
  }
  return std::move(T);
}

// The exact start and goal on the branch the trajectory flies, before any search: a cell
// centre the branch reaches does not make its point reachable within the joint limits.
void TaskRun::refuse_unreachable_ends() {
  if (c.mode != MapMode::FixedAttitudeBranch || find_planner(s.planning.planner).spec.joint_space) return;
  for (const auto& [what, p] : {std::make_pair("start", st.start), std::make_pair("goal", std::optional(T.goal))}) {
    if (!p || !T.message.empty()) continue;
    const std::string why = branch_reaches(c.robot, c.k, R.map, c.Ff.R, *p);
    if (!why.empty()) T.message = std::string("the ") + what + " is not reachable on the arm's IK branch within the "
                                  "joint limits (refused before the search): " + why;
  }
}

// The main planner's path (reduced if asked) and the comparison planners' on the map as built.
void TaskRun::plan_once(int replan) {
  req.reduce = false;
  PlanResult raw = T.message.empty() ? plan(s.planning.planner, pm_task, req) : PlanResult{};
  if (!T.message.empty()) {
    // refused before the search (refuse_unreachable_ends)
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
      PlanResult cmp = plan(name, c.pm, req);
      if (!cmp.infeasible.empty()) {  // a compared planner that honours u_min where the main one does not
        T.message = cmp.infeasible;
        break;
      }
      T.compare.push_back(std::move(cmp));
    }
  }
  c.t_plan += c.run.sw.lap();
}

// No path above u_min: why, as far as the map says.
void TaskRun::no_path() {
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
}

// The joint trajectory along the main path.
void TaskRun::fly_path() {
  c.run.progress("trajectory", double(ti) / s.planning.tasks.size());
  // The arm is where stage 2 left it (the pose at failure up to the controller's tolerance,
  // ee_position_error): the trajectory starts there, with that attitude, and joins the path.
  std::vector<Eigen::Vector3d> wp = T.main.waypoints;
  if (st.start) wp.insert(wp.begin(), R.pose_at_failure.p);  // reach the task's start first
  wp.front() = c.Ff.p;
  // A joint-space planner's path is what the arm flies (its end-effector does not hold the
  // attitude between start and goal); a Cartesian path is followed at the attitude.
  // Its corners are blended where the motion check certifies the blend (smaller blends,
  // then stops, where it does not).
  if (!T.main.joint_path.empty()) {
    TrajectoryOptions jo = c.to;
    for (double f : {0.5, 0.25, 0.125, 0.0}) {
      jo.corners = f > 0 && s.trajectory.corners == Corners::blend ? Corners::blend : Corners::stop;
      jo.blend_fraction = f > 0 ? f : 0.5;
      T.trajectory = joint_path_trajectory(c.robot, c.k, T.main.joint_path, T.goal, c.Ff.R, jo);
      if (!T.trajectory.corners_blended) break;
      if (T.trajectory.ok && (!c.world.active() || check_motion(c.world, T.trajectory.t, T.trajectory.q).ok)) break;
    }
  } else {
    T.trajectory = joint_trajectory(c.robot, c.k, R.q_final, wp, c.Ff.R, c.to);
  }
  T.ok = T.trajectory.ok;
}

// The trajectory, checked for collisions; true: planned again around a cell (re-plan).
bool TaskRun::fly(int replan) {
  fly_path();
  if (!T.ok && T.trajectory.unfollowed_at.allFinite() && replan_around(T.trajectory.unfollowed_at, replan)) return true;
  if (T.ok && c.world.active()) {
    T.collision = check_motion(c.world, T.trajectory.t, T.trajectory.q);
    if (!T.collision.ok) {
      T.ok = false;
      T.collision_pair = c.world.describe(T.collision.contact);
      T.trajectory.message = "trajectory: " + motion_message(c.world, T.collision);
      if (replan_around(fk(c.robot, T.collision.q.data()).p, replan)) return true;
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
  c.t_traj += c.run.sw.lap();
  return false;
}

bool TaskRun::on_path(const Eigen::Vector3d& at) const {
  double d = INFINITY;
  const auto& W = T.main.waypoints;
  for (size_t i = 0; i + 1 < W.size(); ++i) {
    const Eigen::Vector3d u = W[i + 1] - W[i];
    const double f = u.squaredNorm() > 0 ? std::clamp((at - W[i]).dot(u) / u.squaredNorm(), 0.0, 1.0) : 0.0;
    d = std::min(d, (W[i] + f * u - at).norm());
  }
  return d <= std::max(2 * c.to.path_tolerance, 0.1 * R.map.grid.cell);
}

// Around the end-effector's cell where the trajectory cannot go on (collision or branch),
// when that is on the planned path (not on the way to a task's start) and the cell is
// neither the start's nor the goal's; false: no re-plan.
bool TaskRun::replan_around(const Eigen::Vector3d& at, int replan) {
  Index3 cell, cs, cg;
  if (!T.main.joint_path.empty() || replan >= kMaxReplans || !on_path(at) || !R.map.grid.locate(at, cell) ||
      !R.map.grid.locate(T.start, cs) || !R.map.grid.locate(T.goal, cg) || cell == cs || cell == cg ||
      std::isnan(pm_task.u[R.map.grid.flat(cell)]))
    return false;
  if (u_task.empty()) u_task = R.map.ikpi, pm_task.u = u_task.data();
  u_task[R.map.grid.flat(cell)] = NAN;
  std::ostringstream m;
  m << "cell [" << cell[0] << ", " << cell[1] << ", " << cell[2] << "] (end-effector at [" << at.x() << ", " << at.y()
    << ", " << at.z() << "] m): " << T.trajectory.message;
  T.replanned_around.push_back(m.str());
  T.collision = MotionCheck{}, T.collision_pair.clear();
  c.t_traj += c.run.sw.lap();
  return true;
}

}  // namespace

void task_stage(Run& run, const Arm& arm, const CollisionWorld& world, TreatmentResult& R) {
  Tasks c = task_context(run, arm, world, R);
  for (size_t ti = 0; ti < run.s.planning.tasks.size(); ++ti) R.tasks.push_back(TaskRun(c, ti).run());
  R.stage_times.push_back({"planning", c.t_plan});
  R.stage_times.push_back({"trajectory", c.t_traj});
}

}  // namespace freeswing::stages
