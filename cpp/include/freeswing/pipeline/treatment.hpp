#pragma once
// The whole failure treatment of a scenario one C++ function shared by the compiled
// app `freeswing-treat` and `freeswing treat` (which adds figures and the HTML report):
//   lock-angle study → underactuated adjustment of the passive joint → healthy-joint stage →
//   DWWIKP map at the actual lock angle with the attitude at failure → planning of every task
//   (main planner, comparison planners, point reduction) → joint trajectory of the main path.
#include <functional>
#include <string>
#include <vector>

#include "freeswing/dwwikp/dwwikp.hpp"
#include "freeswing/dynamics/healthy_stage.hpp"
#include "freeswing/lock_angle/lock_angle_study.hpp"
#include "freeswing/planning/planner.hpp"
#include "freeswing/pipeline/scenario.hpp"
#include "freeswing/trajectory/trajectory.hpp"
#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing {

struct TaskResult {
  std::string name;
  Eigen::Vector3d start, goal;
  PlanResult main;                   // the scenario's planner (after reduction if asked)
  PlanResult main_raw;               // the same before reduction
  std::vector<PlanResult> compare;   // compare_with planners (not reduced)
  Trajectory trajectory;             // along `main`
  bool ok = false;
  std::string message;
};

struct TreatmentResult {
  Scenario scenario;                 // what was treated
  // exit status: 0 done, 3 infeasible (no lock angle, or no path for a task)
  int status = 0;
  std::string message;
  std::string robot_name;
  int failed = 0;                    // 0-based
  Frame pose_at_failure;
  LockAngleResult lock;
  std::string lock_note;             // why the lock angle differs from the study's free choice
  double unrestricted_best_angle = NAN;  // rad, the study's choice before reachability
  double reach_lo = NAN, reach_hi = NAN; // rad, the passive joint's reachable settling range
  std::string active_joint;          // "J1"
  std::string axis_relation;
  PassiveResult passive;
  PassiveOptions passive_options;
  HealthyResult healthy;
  Eigen::VectorXd q_final;           // after the healthy stage, re-solved at the actual lock angle
  double stage2_final_error = NAN;   // rad, max |q − target| over healthy joints at the end
  double ee_position_error = NAN;    // m, |FK(q_final) − p at failure|
  double ee_attitude_error = NAN;    // rad
  double lock_angle = NAN;           // rad, where the passive joint was braked
  DwwikpMap map;
  std::vector<TaskResult> tasks;
  std::vector<std::pair<std::string, double>> stage_times;  // s
};

struct TreatmentOptions {
  std::function<void(const char* stage, double fraction)> progress;
};

// Throws InputError for a bad scenario (the app's exit code 2).
TreatmentResult treat(const Scenario& scenario, const TreatmentOptions& opt = {});

}  // namespace freeswing
