#pragma once
// A failure-treatment scenario (YAML), read by both `freeswing treat` and the compiled app
// `freeswing-treat`. Every field is validated; errors name the file and the field path
// (e.g. "planning.tasks[1].goal"). Angles in the file carry `_deg`; inside, radians.
#include <Eigen/Dense>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "freeswing/core/units.hpp"
#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/core/robot.hpp"
#include "freeswing/dwwikp/dwwikp.hpp"
#include "freeswing/dwwikp/map_json.hpp"
#include "freeswing/dynamics/underactuated.hpp"
#include "freeswing/lock_angle/lock_angle_study.hpp"
#include "freeswing/planning/planner.hpp"
#include "freeswing/trajectory/trajectory.hpp"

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

  // Every default is the stage's option struct's (the one source the CLI and Python read too).
  // Defaults that depend on the arm's size are 0 there and resolved by the stages from the robot
  // (docs/defaults.md); the summary reports the values used.
  struct LockAngle {
    double step = LockAngleOptions{}.step;           // rad
    std::optional<std::pair<double, double>> range;  // rad; default the joint's limits (one turn)
    bool absolute_thresholds = LockAngleOptions{}.threshold_rule == ThresholdRule::Absolute;
    ThresholdRule threshold_rule = LockAngleOptions{}.threshold_rule;  // thresholds: {margin} / {top_fraction} / values
    double margin = LockAngleOptions{}.relative_margin;     // thresholds: {margin} (the default rule)
    double top_fraction = LockAngleOptions{}.top_fraction;  // thresholds: {top_fraction}
    double w_min = LockAngleOptions{}.w_min, kappa_max = LockAngleOptions{}.kappa_max,
           s_min = LockAngleOptions{}.s_min;
    std::int64_t samples = LockAngleOptions{}.samples;  // 0 = 10 per 3 cells of the common grid
    int seeds = LockAngleOptions{}.seeds;
    double cell = LockAngleOptions{}.cell;               // 0 = the arm's reach / 25
    double characteristic_length = LockAngleOptions{}.char_length;
    // among tied angles: least joint motion first ("nearest"), or "ikpi" first
    std::string choose = to_string(LockAngleOptions{}.choose);
    bool converge = LockAngleOptions{}.converge;
  } lock_angle;

  struct Ik {
    int multistart_seeds = 0;  // 0 = the solver's default
    int sweep_samples = 0;
  } ik;

  struct Adjustment {
    std::string controller = PassiveOptions{}.controller;
    std::optional<double> omega_n, zeta, friction;  // default: the controller's own
    double dt = PassiveOptions{}.dt;
    double t_max = PassiveOptions{}.t_max;
    // The healthy-joint stage may not take the end-effector farther than this from its pose at
    // failure (m); none = no bound.
    std::optional<double> max_ee_excursion_m;
    std::map<std::string, double> params;  // the controller's own (ControllerSpec::params)
    // The active joint(s): auto | front | back | J3 | [J3, J5] | all (dynamics/active_joints.hpp).
    std::string active = "auto";
    std::string brake = PassiveOptions{}.brake;  // auto | settled | in-motion
    // More lock angles of set C tried when every motion to the chosen one is refused by a
    // judgement (collision or brake); each costs a round of attempts (docs/collision.md).
    int rechoices = 3;
  } adjustment;

  struct Map {
    // The treatment's own choice: the branch the arm can follow (MapOptions' default is the
    // fixed-attitude map, every IK solution).
    std::string mode = "fixed-attitude-branch";
    double cell = MapOptions{}.cell;                 // 0 = the arm's reach / 25
    std::optional<Eigen::Matrix<double, 6, 1>> box;  // xmin ymin zmin xmax ymax zmax
    std::int64_t samples = MapOptions{}.samples;
    std::string kappa_scale = kappa_scale_name(MapOptions{}.kappa_scale);
    // fixed-attitude-branch (dwwikp.hpp MapOptions; 0 = the arm's default)
    double branch_max_step = MapOptions{}.branch_max_step;                        // rad
    double branch_start_step = MapOptions{}.branch_start_step;                    // m
    double branch_start_attitude_step = MapOptions{}.branch_start_attitude_step;  // rad
    double branch_start_joint_step = MapOptions{}.branch_start_joint_step;        // rad
  } map;

  struct Planning {
    std::string planner = kDefaultPlanner;
    std::vector<std::string> compare_with{"astar"};
    double r = PlanRequest{}.r;
    double u_min = PlanRequest{}.u_min;
    bool reduce = true;  // the treatment follows the reduced path (paper §4.2.3); plan() alone does not reduce
    bool corner_cutting = PlanRequest{}.corner_cutting;  // true: the paper's geometry (see PlanRequest)
    std::vector<ScenarioTask> tasks;
  } planning;

  std::vector<Obstacle> obstacles;  // base frame (docs/collision.md)
  CollisionSettings collision;

  struct TrajectorySettings {
    double ds = TrajectoryOptions{}.ds, dt = TrajectoryOptions{}.dt,
           path_tolerance = TrajectoryOptions{}.path_tolerance;
    // a joint-space path's corners (Cartesian corners are stops): blended where the motion check
    // certifies the blend, else stops (task_stage.cpp)
    Corners corners = Corners::blend;
  } trajectory;
};

// data_dir: where packaged robots live (for `robot: ssrms_bupt` style names); may be empty.
// The robot is loaded and checked against the scenario (the failed joint, the configuration at
// failure within the limits, and whether the arm can still hold a pose with that joint locked).
Scenario load_scenario(const std::string& path, const std::string& data_dir = "");

// An atlas file (docs/atlas.md): a scenario without the state at failure (the mission gives it,
// one row per state and joint) plus the mission, the joints and the output folder. The same
// reader as load_scenario: the same fields, caps and messages. It is read in layers, each over
// the one before: the atlas file, a tasks file (its `tasks`, `planning` and `map`), then the
// command line's options (YAML or JSON text in the same fields).
enum class AtlasLayerKind { Atlas, Tasks };
struct AtlasLayer {
  std::string path;  // names the layer in messages; relative paths resolve against its folder
  std::string text;  // its YAML; empty: read from `path`
  AtlasLayerKind kind = AtlasLayerKind::Atlas;
};
struct AtlasFile {
  Scenario scenario;                // failed_joint and q_at_failure empty; tasks may be empty
  std::string mission, out;         // resolved against the layer that gave them; "" = not given
  std::vector<std::string> joints;  // as written ("J2" or "2"); empty = every joint
  std::string robot_file;           // load_atlas's robot_file
};
// robot_file: non-empty, the robot file to use whatever the layers name (a worker's copy of it;
// the layers still give a URDF tree's chain).
AtlasFile load_atlas(const std::vector<AtlasLayer>& layers, const std::string& data_dir = "",
                     const std::string& robot_file = "");

// The scenario of one atlas row: the atlas's scenario at the state (failed joint, q, dq; rad),
// checked as load_scenario checks a scenario (joint, limits, redundancy). Throws InputError.
Scenario atlas_state_scenario(const AtlasFile& atlas, const std::string& failed_joint,
                              const Eigen::VectorXd& q, const Eigen::VectorXd& dq, std::uint64_t seed);

// Why the arm cannot be treated for a failure of joint `failed` (0-based), or "" if it can: the
// locked arm must keep exactly six joints that move the end-effector in all six directions.
std::string redundancy_refusal(const Robot& robot, int failed);

}  // namespace freeswing
