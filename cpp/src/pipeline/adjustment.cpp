#include "freeswing/pipeline/adjustment.hpp"

#include <cstdio>
#include <cmath>
#include <sstream>

#include "freeswing/core/error.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/ik/ik.hpp"
#include "freeswing/trajectory/trajectory.hpp"

namespace freeswing {

namespace {
// An angle for a message: "%.6g deg", or "%.6g rad" where degrees would overflow (1e308 rad was
// "inf deg").
std::string angle_text(double rad) {
  char b[48];
  const double d = rad * kDegPerRad;
  if (std::isfinite(d)) std::snprintf(b, sizeof b, "%.6g deg", d);
  else std::snprintf(b, sizeof b, "%.6g rad", rad);
  return b;
}
}  // namespace


ReducedModel adjustment_model(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                              const AdjustmentOptions& o) {
  return ReducedModel(robot, failed, q, o.side, o.gravity, dq);
}

void run_passive_stage(const Robot& robot, const ReducedModel& model, double target, const AdjustmentOptions& o,
                       AdjustmentResult& r) {
  r.failed = model.passive_joint();
  r.active = model.active_joint();
  r.active_joint = robot.joints()[r.active].name;
  r.axis_relation = to_string(model.axis_relation());
  r.q_failure = model.q0();
  r.dq_failure = model.dq_at_failure().size() ? model.dq_at_failure() : Eigen::VectorXd::Zero(robot.n());
  r.pose_at_failure = fk(robot, r.q_failure.data());
  r.target = target;
  r.limits = motion_limits(robot, o.limits);
  const Joint& P = robot.joints()[r.failed];
  if (!(target >= P.lower - 1e-9 && target <= P.upper + 1e-9)) {
    std::ostringstream s;
    s << "target: " << angle_text(target) << " is outside the limits of " << P.name << " ["
      << P.lower * kDegPerRad << ", " << P.upper * kDegPerRad << "] deg";
    throw InputError(s.str());
  }
  PassiveOptions po = o.passive;
  // The active joint's rate limits: the scenario's (if any) applied like everywhere else.
  po.active_max_velocity = r.limits.velocity(r.active);
  po.active_max_acceleration = r.limits.acceleration(r.active);
  r.passive_options = po;
  r.passive_options.friction = friction_for(model, po);
  r.passive = adjust_passive(model, target, po);
  r.passive.limits.velocity_source = r.limits.velocity_source[r.active];
  r.passive.limits.acceleration_source = r.limits.acceleration_source[r.active];
  r.lock_angle = r.passive.passive_final;
  r.q_post_brake = r.q_failure;
  r.q_post_brake(r.active) = r.passive.active_final;
  r.q_post_brake(r.failed) = r.lock_angle;
  r.max_ee_excursion = o.max_ee_excursion;
  double ex = 0;
  Eigen::VectorXd q = r.q_failure;
  const Series& S = r.passive.series;
  r.passive_excursion.resize(S.t.size());
  for (size_t i = 0; i < S.t.size(); ++i) {
    q(r.active) = S.qa[i], q(r.failed) = S.qp[i];
    r.passive_excursion[i] = (fk(robot, q.data()).p - r.pose_at_failure.p).norm();
    ex = std::max(ex, r.passive_excursion[i]);
  }
  r.passive_max_ee_excursion = ex;
}

Eigen::VectorXd nearest_final_configuration(const Robot& robot, const AdjustmentResult& r) {
  IkSolutions sol;
  ik_locked(robot, r.failed, r.lock_angle, r.pose_at_failure, sol);
  Eigen::VectorXd best;
  double best_d = INFINITY;
  for (int i = 0; i < sol.size(); ++i) {
    const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(sol[i], robot.n());
    const double d = joint_motion(robot, r.q_post_brake, q).norm();
    if (d < best_d) best_d = d, best = q;
  }
  return best;
}

void run_healthy_stage(const Robot& robot, const Eigen::VectorXd& final_q, const std::string& source,
                       const AdjustmentOptions& o, AdjustmentResult& r) {
  robot.check_q(final_q, "final_q");
  // Re-solved at the angle the brake caught (within tol_q of the target), so the end-effector
  // returns to the pose at failure.
  Eigen::VectorXd target = final_q;
  target(r.failed) = r.lock_angle;
  if (!track_pose(robot, r.failed, target, r.pose_at_failure.p, r.pose_at_failure.R, 1e-12))
    target = final_q, target(r.failed) = r.lock_angle;
  r.final_q = target;
  r.final_q_source = source;
  HealthyOptions ho;
  ho.gains = r.passive_options.gains;
  ho.dt = r.passive_options.dt;
  ho.t_max = r.passive_options.t_max;
  ho.gravity = o.gravity;
  ho.tol_q = o.healthy_tol_q;
  ho.record_dt = o.healthy_record_dt;
  ho.limits = r.limits;
  ho.excursion_from = r.pose_at_failure.p;
  r.healthy = adjust_healthy(robot, r.failed, r.lock_angle, r.q_post_brake, target, ho);
  r.healthy_done = true;
  r.q_final = r.healthy.q_reached;
  const Frame F = fk(robot, r.q_final.data());
  r.ee_position_error = (F.p - r.pose_at_failure.p).norm();
  r.ee_attitude_error = rotation_error(F.R, r.pose_at_failure.R).norm();
  if (r.healthy.max_ee_excursion > o.max_ee_excursion) {
    std::ostringstream s;
    s << "healthy-joint stage: the motion to the final configuration takes the end-effector "
      << r.healthy.max_ee_excursion << " m from its pose at failure, more than max_ee_excursion_m = "
      << o.max_ee_excursion << " m";
    r.status = 3;
    r.message = s.str();
  }
}

AdjustmentResult adjust(const Robot& robot, int failed, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                        double target, const Eigen::VectorXd* final_q, const AdjustmentOptions& o) {
  robot.check_q(q, "q");
  require(std::isfinite(target), "target: must be finite");
  const ReducedModel model = adjustment_model(robot, failed, q, dq, o);
  AdjustmentResult r;
  run_passive_stage(robot, model, target, o, r);
  if (!r.passive.settled) {
    r.status = 3;
    r.message = "adjustment: the passive joint did not settle at the target within t_max";
    return r;
  }
  Eigen::VectorXd fq;
  std::string source = "given";
  if (final_q) {
    robot.check_q(*final_q, "final_q");
    if (std::abs((*final_q)(r.failed) - target) > 0.01 * kRadPerDeg) {
      std::ostringstream s;
      s << "final_q: its " << robot.joints()[r.failed].name << " entry " << angle_text((*final_q)(r.failed))
        << " is not the target " << angle_text(target);
      throw InputError(s.str());
    }
    fq = *final_q;
  } else {
    fq = nearest_final_configuration(robot, r);
    source = "ik-nearest";
    if (!fq.size()) {
      std::ostringstream s;
      s << "final_q: no configuration with " << robot.joints()[r.failed].name << " at "
        << r.lock_angle * kDegPerRad << " deg reaches the pose at failure; give final_q";
      throw InputError(s.str());
    }
  }
  run_healthy_stage(robot, fq, source, o, r);
  return r;
}

}  // namespace freeswing
