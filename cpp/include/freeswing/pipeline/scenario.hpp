#pragma once
// A failure-treatment scenario (YAML), read by both `freeswing treat` and the compiled app
// `freeswing-treat`. Every field is validated; errors name the file and the field path
// (e.g. "planning.tasks[1].goal"). Angles in the file carry `_deg`; inside, radians.
#include <Eigen/Dense>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "freeswing/core/units.hpp"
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

  struct LockAngle {
    double step = kRadPerDeg;                 // rad
    std::optional<std::pair<double, double>> range;  // rad; default the joint's limits
    double w_min = 100, kappa_max = 9, s_min = 0.85;
    std::int64_t samples = 50000;
    int seeds = 3;
    double cell = 0.5;
    double characteristic_length = 0;
  } lock_angle;

  struct Adjustment {
    std::string controller = "pd-shooting";
    std::optional<double> omega_n, zeta, friction;  // default: the controller's own
    double dt = 1e-3;
    double t_max = 200;
    bool gravity = false;
  } adjustment;

  struct Map {
    std::string mode = "fixed-attitude";
    double cell = 0.5;
    std::optional<Eigen::Matrix<double, 6, 1>> box;  // xmin ymin zmin xmax ymax zmax
    std::int64_t samples = 200000;
    std::string kappa_scale = "log";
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

  struct TrajectorySettings {
    double ds = 0.01, dt = 0.05, path_tolerance = 1e-3;
  } trajectory;
};

// data_dir: where packaged robots live (for `robot: ssrms_bupt` style names); may be empty.
Scenario load_scenario(const std::string& path, const std::string& data_dir = "");

}  // namespace freeswing
