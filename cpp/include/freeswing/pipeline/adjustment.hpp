#pragma once
// The adjustment after the failure (docs/method.md §5, paper §3.2), in one implementation shared by
// `treat()` (the whole treatment), `freeswing adjust` and Python's `freeswing.adjust`:
//  1. the passive joint is driven to its target by the active joint and braked there
//     (underactuated.hpp: the active joint within its speed/acceleration/torque limits, the
//     passive joint's position limits as stops);
//  2. the healthy joints move, along a synchronised limit-respecting motion tracked by computed
//     torque (healthy_stage.hpp), to the final configuration re-solved at the angle the brake
//     actually caught, so the end-effector comes back to its pose at failure.
// The end-effector excursion from the pose at failure is measured in both stages.
#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/dynamics/active_joints.hpp"
#include "freeswing/dynamics/healthy_stage.hpp"
#include "freeswing/dynamics/reachable_band.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing {

struct AdjustmentResult;

struct AdjustmentOptions {
  PassiveOptions passive;              // controller, gains, friction, dt, t_max, …
  // The active joint(s) (active_joints.hpp). auto: the paper's neighbour if it reaches the
  // target, else the single healthy joint that brakes the passive one soonest (least
  // passive_settle_time); a controller that reaches with no joint hands over to the next
  // registered one (other_controllers).
  ActiveSpec active;
  bool other_controllers = true;
  // Set-points per healthy joint for the reachable bands (AdjustmentResult::bands); 0 = none.
  int band_samples = 25;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // m/s², base frame
  LimitOverrides limits;               // scenario speed/acceleration limits (joint_limits.hpp)
  double healthy_tol_q = HealthyOptions{}.tol_q;  // 0.001°: the end-effector back within ~0.2 mm on 10 m arms
  double healthy_record_dt = HealthyOptions{}.record_dt;  // s
  double max_ee_excursion = INFINITY;  // m: a healthy-joint motion going farther is infeasible
  // The world the passive-stage motion must keep clear of (null: not checked). Each attempt that
  // reaches is judged on its whole-arm motion (certified between samples): one that collides is
  // refused, its message naming the time and the pair, and the next attempt is tried.
  const CollisionWorld* collision = nullptr;
  // The healthy-joint stage judged within the attempts too (with `collision`): the final
  // configuration for an attempt's braked state (an empty vector: not judged). An attempt whose
  // passive motion is clear has its healthy-joint motion run from where it leaves the arm; one
  // that collides is refused ("the healthy-joint stage collides at t = …: pair", its series kept
  // in the result as the finding) and the next attempt is tried. Null: not judged here.
  std::function<Eigen::VectorXd(const AdjustmentResult&)> healthy_final;
};

// One (controller, active joint) tried by the passive stage, in order.
struct ActiveAttempt {
  std::string controller;
  int active = 0;                      // 0-based (the first of `joints` for a several-joint controller)
  std::vector<int> joints;             // several at once (ocp): all of them; empty: `active` alone
  bool reached = false;                // the passive joint was braked at the target
  double passive_settle_time = NAN;    // s, when reached
  double closest = NAN;                // rad: where it ended, or the nearest angle of its band
  std::string message;                 // the refusal, or why it was passed over
};

struct AdjustmentResult {
  int status = 0;                      // 0 done, 3 infeasible (message says why)
  std::string message;
  int failed = 0, active = 0;          // 0-based
  std::string active_joint, axis_relation;
  Frame pose_at_failure;
  Eigen::VectorXd q_failure, dq_failure;
  double target = NAN;                 // rad, the passive joint's target
  PassiveOptions passive_options;      // as used (friction resolved)
  MotionLimits limits;
  PassiveResult passive;
  std::string active_spec = "auto";    // as asked (ActiveSpec::text)
  std::string decision;                // why this controller and active joint (and not the earlier ones)
  std::vector<ActiveAttempt> attempts; // every (controller, active joint) tried, in order
  std::vector<ActiveJointBand> bands;  // per healthy joint, when band_samples > 0
  Eigen::VectorXd q_post_brake;        // the arm once the passive joint is braked and the active one at rest
  double lock_angle = NAN;             // rad, where the brake caught the passive joint
  double passive_max_ee_excursion = NAN;  // m, over the recorded passive-stage samples
  // The passive-stage motion against AdjustmentOptions::collision (when given and the stage ran):
  // ok for a chosen motion; the contact of a refused one.
  bool passive_collision_checked = false;
  MotionCheck passive_collision;
  // The healthy-joint motion from this braked state against AdjustmentOptions::collision, when
  // AdjustmentOptions::healthy_final judged it within the attempts (healthy: its series, from
  // healthy_judged_from).
  bool healthy_collision_checked = false;
  MotionCheck healthy_collision;
  Eigen::VectorXd healthy_judged_from;  // the final configuration given to that healthy stage
  std::vector<double> passive_excursion;  // m, end-effector distance from its pose at failure per recorded passive sample
  // Every joint's torque per recorded passive sample (row-major, samples × n, N·m): the active
  // joint's commanded torque; the others' from the full arm's inverse dynamics (KDL RNE) along
  // the simulated motion: the passive joint's is its friction −μ q̇p until the brake engages and
  // the brake's holding torque after, the locked joints' their brakes' holding torques.
  std::vector<double> passive_joint_torque;
  // The failed joint's brake (dynamics/brake_hold.hpp; limits.brake_torque: the robot file's or
  // the scenario's): the torque it must hold once engaged, the passive row of the whole arm's
  // inverse dynamics with its own rate and acceleration zero, over the recorded passive-stage
  // samples after the brake and every step of the healthy-joint stage. Where a brake torque is
  // given, an attempt needing more is refused (its message names the stage, time and torques).
  double brake_torque = 0;             // N·m available (0: not given, not checked)
  std::string brake_torque_source;     // "file", "scenario", "" (none)
  double peak_holding_torque = NAN;    // N·m needed, max |τ_p| over both parts (NaN: none ran)
  double peak_holding_time = NAN;      // s, within peak_holding_stage
  std::string peak_holding_stage;      // "passive" (after the brake) or "healthy"
  double holding_torque_ratio = NAN;   // peak_holding_torque / brake_torque (NaN: no brake torque)
  double passive_holding_torque = NAN, passive_holding_time = NAN;  // the passive stage's part (N·m, s)
  std::string brake_refusal;           // the brake cannot hold the healthy-joint stage (status 3)
  double max_ee_excursion = INFINITY;  // m, the bound the healthy-joint motion was held to
  Eigen::VectorXd final_q;             // the healthy stage's target (re-solved at lock_angle)
  std::string final_q_source;          // "given", "ik-nearest"
  HealthyResult healthy;
  bool healthy_done = false;
  Eigen::VectorXd q_final;             // reached
  double ee_position_error = NAN, ee_attitude_error = NAN;  // m, rad: |FK(q_final) − pose at failure|
};

// The reduced model the adjustment uses.
ReducedModel adjustment_model(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                              const AdjustmentOptions& o);

// Stage 1 into `r` (fills everything up to lock_angle); when the controller refuses, fills the
// state at failure and r.passive (its `refusal` says why) and stops there.
void run_passive_stage(const Robot& robot, const ReducedModel& model, double target, const AdjustmentOptions& o,
                       AdjustmentResult& r);

// Stage 1 with the active joint(s) of o.active (see AdjustmentOptions::active): every candidate
// tried is in r.attempts and the choice in r.decision. Returns false (r.message: each
// controller's and joint's refusal and closest angle) when none brakes the passive joint at
// the target.
bool run_passive_stage(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                       double target, const AdjustmentOptions& o, AdjustmentResult& r);

// The IK solution with the passive joint at r.lock_angle that reaches the pose at failure with
// the least joint motion from the post-brake configuration (empty if none).
Eigen::VectorXd nearest_final_configuration(const Robot& robot, const AdjustmentResult& r);

// Stage 2 into `r`, to final_q (its failed-joint entry is replaced by the brake angle and the
// healthy joints re-solved there to the pose at failure). Sets status 3 when the motion takes
// the end-effector farther than o.max_ee_excursion, or when the motion cannot keep the limits
// (r.healthy.refusal, also r.message; healthy_done stays false).
void run_healthy_stage(const Robot& robot, const Eigen::VectorXd& final_q, const std::string& source,
                       const AdjustmentOptions& o, AdjustmentResult& r);

// Both stages. final_q: the final configuration (null: nearest_final_configuration).
AdjustmentResult adjust(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                        double target, const Eigen::VectorXd* final_q, const AdjustmentOptions& o);

}  // namespace freeswing
