#pragma once
// A failure-treatment scenario (YAML), read by both `freeswing treat` and the compiled app
// `freeswing-treat`. Every field is validated; errors name the file and the field path
// (e.g. "planning.tasks[1].goal"). Angles in the file carry `_deg`; inside, radians.
#include <Eigen/Dense>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/core/robot.hpp"

namespace freeswing {

struct ScenarioTask {
  std::string name;
  std::optional<Eigen::Vector3d> start;  // default: the end-effector position at failure
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
};

struct Scenario {
  std::string path;         // the file it came from
  std::string name;
  std::string description;
  std::string robot_path;   // resolved: relative to the scenario file, or packaged robots/
  ChainSelection robot_chain;  // URDF base/tip links (robot: {file, base_link, tip_link})
  std::string failed_joint; // "J2" (as written; resolved against the robot later)
  Eigen::VectorXd q_at_failure;   // rad
  Eigen::VectorXd dq_at_failure;  // rad/s (zeros if not given)
  std::uint64_t seed = 1;
  std::optional<Eigen::Vector3d> gravity;  // m/s², base frame; none = orbit
  LimitOverrides limits;          // rad/s, rad/s²: speed/acceleration limits (see joint_limits.hpp)

  // Defaults that depend on the arm's size are 0 here and resolved by the stages from the
  // robot (docs/defaults.md); the summary reports the values used.
  struct LockAngle {
    double step = M_PI / 180.0;                 // rad
    std::optional<std::pair<double, double>> range;  // rad; default the joint's limits (one turn)
    bool absolute_thresholds = false;           // thresholds: {manipulability, …} given
    double top_fraction = 0.1;                  // thresholds: {top_fraction} (the default rule)
    double w_min = 100, kappa_max = 9, s_min = 0.85;
    std::int64_t samples = 0;                   // 0 = 10 per 3 cells of the common grid
    int seeds = 3;
    double cell = 0;                            // 0 = the arm's reach / 25
    double characteristic_length = 0;
    std::string choose = "nearest";  // among tied angles: least joint motion first, or "ikpi" first
    bool converge = false;
  } lock_angle;

  struct Ik {
    int multistart_seeds = 0;  // 0 = the solver's default
    int sweep_samples = 0;
  } ik;

  struct Adjustment {
    std::string controller = "pd-shooting";
    std::optional<double> omega_n, zeta, friction;  // default: the controller's own
    double dt = 1e-3;
    double t_max = 200;
    // The healthy-joint stage may not take the end-effector farther than this from its pose at
    // failure (m); none = no bound.
    std::optional<double> max_ee_excursion_m;
  } adjustment;

  struct Map {
    std::string mode = "fixed-attitude-branch";  // the branch the arm can follow
    double cell = 0;                             // 0 = the arm's reach / 25
    std::optional<Eigen::Matrix<double, 6, 1>> box;  // xmin ymin zmin xmax ymax zmax
    std::int64_t samples = 200000;
    std::string kappa_scale = "log";
    // fixed-attitude-branch (dwwikp.hpp MapOptions; 0 = the arm's default)
    double branch_max_step = 0;            // rad
    double branch_start_step = 0;          // m
    double branch_start_attitude_step = 0.5 * M_PI / 180.0;  // rad
    double branch_start_joint_step = 2.0 * M_PI / 180.0;     // rad
  } map;

  struct Planning {
    std::string planner = "astar-ikpi";
    std::vector<std::string> compare_with{"astar"};
    double r = 5.0;
    double u_min = 1.2;
    bool reduce = true;
    bool corner_cutting = false;  // true: the paper's geometry (see PlanRequest)
    std::vector<ScenarioTask> tasks;
  } planning;

  std::vector<Obstacle> obstacles;  // base frame (docs/collision.md)
  CollisionSettings collision;

  struct TrajectorySettings {
    double ds = 0.01, dt = 0.05, path_tolerance = 1e-3;
  } trajectory;
};

// data_dir: where packaged robots live (for `robot: ssrms_bupt` style names); may be empty.
// The robot is loaded and checked against the scenario (the failed joint, the configuration at
// failure within the limits, and whether the arm can still hold a pose with that joint locked).
Scenario load_scenario(const std::string& path, const std::string& data_dir = "");

// Why the arm cannot be treated for a failure of joint `failed` (0-based), or "" if it can: the
// locked arm must keep exactly six joints that move the end-effector in all six directions.
std::string redundancy_refusal(const Robot& robot, int failed);

}  // namespace freeswing
