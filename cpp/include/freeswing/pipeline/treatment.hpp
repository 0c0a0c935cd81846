#pragma once
// The whole failure treatment of a scenario one C++ function shared by the compiled
// app `freeswing-treat` and `freeswing treat` (which adds figures and the HTML report):
//   lock-angle study → underactuated adjustment of the passive joint → healthy-joint stage →
//   DWWIKP map at the actual lock angle with the attitude at failure → planning of every task
//   (main planner, comparison planners, point reduction) → joint trajectory of the main path.
#include <functional>
#include <string>
#include <vector>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/caps.hpp"
#include "freeswing/dwwikp/dwwikp.hpp"
#include "freeswing/lock_angle/lock_angle_study.hpp"
#include "freeswing/pipeline/adjustment.hpp"
#include "freeswing/pipeline/outcome.hpp"
#include "freeswing/pipeline/scenario.hpp"
#include "freeswing/planning/planner.hpp"
#include "freeswing/trajectory/trajectory.hpp"

namespace freeswing {

struct TaskResult {
  std::string name;
  Eigen::Vector3d start, goal;
  PlanResult main;                   // the scenario's planner (after reduction if asked)
  PlanResult main_raw;               // the same before reduction
  std::vector<PlanResult> compare;   // compare_with planners (not reduced)
  Trajectory trajectory;             // along `main`
  MotionCheck collision;             // of the trajectory (ok when nothing is checked)
  std::string collision_pair;        // the pair it met, when it collides
  // The cells the path was planned again around, each with the earlier trajectory's contact there
  // (a fixed-attitude map's path the arm's branch cannot fly; task_stage.cpp, kMaxReplans).
  std::vector<std::string> replanned_around;
  bool ok = false;
  std::string message;
};

struct TreatmentResult {
  Scenario scenario;                 // what was treated
  // exit status: 0 done, 3 infeasible (no lock angle, the joint cannot be brought to it, a
  // healthy-joint motion beyond max_ee_excursion_m, no path, a path the arm cannot follow)
  int status = 0;
  std::string message;
  Outcome outcome = Outcome::Done;   // status said as an enum (outcome.hpp)
  Stage stage = Stage::Trajectory;   // the stage that decided it (Done: the last stage run)
  std::string robot_name;
  double reach = NAN;                // m, arm_reach: the scale of the arm's defaults
  int failed = 0;                    // 0-based
  Frame pose_at_failure;
  MotionLimits limits;               // every commanded motion's limits (joint_limits.hpp)
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  LockAngleResult lock;
  std::string lock_note;             // why the lock angle differs from the study's free choice
  double unrestricted_best_angle = NAN;  // rad, the study's choice before reachability
  double reach_lo = NAN, reach_hi = NAN; // rad, the passive joint's reachable settling range
  std::string active_joint;          // "J1"
  std::string axis_relation;
  AdjustmentResult adjustment;       // both adjustment stages (adjustment.hpp)
  double max_ee_excursion = INFINITY;  // m, the scenario's bound on the healthy-joint stage
  Eigen::VectorXd q_final;           // after the healthy stage
  double lock_angle = NAN;           // rad, where the passive joint was braked
  DwwikpMap map;
  // Collisions (docs/collision.md): what was checked and what each motion met.
  struct Collision {
    bool active = false;             // robot shapes and something to check them against
    std::vector<Obstacle> obstacles;
    std::vector<std::pair<std::string, std::string>> self_pairs;
    double clearance = 0;
    bool at_failure = false;         // the configuration at failure already collides
    std::string at_failure_pair;     // "link L3 and obstacle 'truss'"
    double at_failure_depth = 0;     // m, the contact's penetration depth
    std::vector<AllowedPair> allowed_pairs;  // link pairs not checked, with their reasons
    std::string matrix_source;       // "srdf", "sampled", "cache" or ""
    // The two adjustment stages: the arm has to make them, so a contact along either makes
    // the treatment infeasible; both report their closest approach.
    MotionCheck passive, healthy;
    std::string passive_pair, healthy_pair;
    std::vector<std::string> warnings;
  } collision;
  std::vector<TaskResult> tasks;
  std::vector<std::pair<std::string, double>> stage_times;  // s
};

// The last stage treat() runs (the atlas asks for the stages its rows report): the lock-angle
// study, both adjustment stages, the map and every task's path, or everything (the trajectory).
enum class StopAfter { Study, Adjustment, Plan, Trajectory };
const char* to_string(StopAfter s);
StopAfter parse_stop_after(const std::string& s);  // "study" | "adjustment" | "plan" | "trajectory"

struct TreatmentOptions {
  StopAfter stop_after = StopAfter::Trajectory;
  std::function<void(const char* stage, double fraction)> progress;
  std::string choose;  // non-empty: overrides the scenario's lock_angle.choose ("nearest" | "ikpi")
  // The run's one memory budget (bytes), shared by every stage; refused above the machine's
  // physical memory (caps.hpp).
  double memory_budget_bytes = caps::default_memory_budget();
};

// Throws InputError for a bad scenario (the app's exit code 2), before any stage's work when the
// scenario itself is malformed or asks for more than a cap; status 3 is a well-formed problem
// without a solution.
TreatmentResult treat(const Scenario& scenario, const TreatmentOptions& opt = {});

// The checks treat() makes before any stage's work: the robot file, the failed joint, the
// configuration at failure, the memory budget, the map's size and the dynamics model. Throws
// InputError naming the file and the field.
void check_scenario(const Scenario& scenario, const TreatmentOptions& opt = {});

}  // namespace freeswing
