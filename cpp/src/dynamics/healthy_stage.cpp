#include "freeswing/dynamics/healthy_stage.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/motion_profile.hpp"
#include "freeswing/dynamics/brake_hold.hpp"

namespace freeswing {

namespace {

// One tracked run of the reference at `scale` of the acceleration limits.
HealthyResult run(const Robot& robot, int locked, double lock_angle, const Eigen::VectorXd& q_start,
                  const Eigen::VectorXd& final_q, const HealthyOptions& o, const MotionLimits& L,
                  double scale, double& torque_scale_needed, std::string& refusal) {
  LockedArm arm(robot, locked, lock_angle, o.gravity);
  LockedArmSim sim(arm, o.dt);
  const int d = arm.dof(), n = robot.n();
  HealthyResult r;
  r.free_joints = arm.free_joints();
  r.peak_torque.assign(d, 0.0);
  Eigen::VectorXd q0(d), delta(d), vmax(d), amax(d);
  const Eigen::VectorXd full_delta = joint_motion(robot, q_start, final_q);
  r.motion = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < d; ++i) {
    const int j = r.free_joints[i];
    q0(i) = q_start(j);
    delta(i) = full_delta(j);
    r.motion(j) = delta(i);
    vmax(i) = o.limit_margin * L.velocity(j) * std::sqrt(scale);
    amax(i) = o.limit_margin * L.acceleration(j) * scale;
  }
  const SyncedMove ref(q0, delta, vmax, amax);
  r.duration = ref.duration();
  caps::check_count((r.duration + o.t_max) / o.dt, caps::kSimulationSteps, "dt",
                    "the simulation steps (motion duration + t_max) / dt");
  const Eigen::Vector3d p0 = o.excursion_from.allFinite() ? Eigen::Vector3d(o.excursion_from)
                                                           : fk(robot, q_start.data()).p;
  ArmState x(2 * d + 1);
  x.head(d) = q0;
  x.segment(d, d).setZero();
  x(2 * d) = 0;
  const long stride = std::max(1L, std::lround(o.record_dt / o.dt));
  const long steps = static_cast<long>(std::ceil((r.duration + o.t_max) / o.dt));
  MatJ M;
  VecJ h, g, tau(d), v(d), e(d);
  Eigen::VectorXd qr(d), dqr(d), ddqr(d), qr1(d), dqr1(d), ddqr1(d), dq_prev(d);
  bool any_torque = false;
  for (int i = 0; i < d; ++i) any_torque |= L.has_torque(r.free_joints[i]);
  if (any_torque) r.peak_torque_ratio = 0;
  torque_scale_needed = 1;
  double t = 0, excursion = 0;
  auto measure = [&]() {
    const Eigen::VectorXd q = arm.full(x.data());
    excursion = (fk(robot, q.data()).p - p0).norm();
    r.max_ee_excursion = std::max(r.max_ee_excursion, excursion);
    return q;
  };
  auto record = [&]() {
    const Eigen::VectorXd q = measure();
    r.t.push_back(t);
    r.Q.insert(r.Q.end(), q.data(), q.data() + n);
    r.excursion.push_back(excursion);
  };
  BrakeHold hold(robot, locked, o.gravity);
  HoldPeak hold_peak;
  Eigen::VectorXd qf(n), dqf = Eigen::VectorXd::Zero(n), ddqf = Eigen::VectorXd::Zero(n);
  const auto target = (q0 + delta).eval();
  for (long k = 0; k < steps; ++k) {
    ref.at(t, qr, dqr, ddqr);
    e = target - x.head(d);
    if (t >= r.duration && e.cwiseAbs().maxCoeff() < o.tol_q && x.segment(d, d).cwiseAbs().maxCoeff() < o.tol_v) {
      r.settled = true;
      break;
    }
    if (k % stride == 0) record(); else measure();
    arm.evaluate(x.data(), x.data() + d, M, h, g);
    // Feed-forward: the reference's mean acceleration over the control step [t, t + dt], not its
    // value at t. The torque is held over the step, so this integrates to the reference's velocity
    // at the next sample wherever the profile's corners fall; the sampled value would carry a
    // whole step of a_max across a corner, which the feedback then corrects beyond the limit.
    ref.at(t + o.dt, qr1, dqr1, ddqr1);
    v = (dqr1 - dqr) / o.dt + o.gains.kd() * (dqr - x.segment(d, d)) + o.gains.kp() * (qr - x.head(d));
    tau = M * v + h + g;
    {  // the brake's torque: the healthy joints' accelerations under the held torque
      const VecJ a = M.ldlt().solve(tau - h - g);
      qf = arm.full(x.data());
      for (int i = 0; i < d; ++i) dqf(r.free_joints[i]) = x(d + i), ddqf(r.free_joints[i]) = a(i);
      hold_peak.add(t, hold.torque(qf.data(), dqf.data(), ddqf.data()));
    }
    for (int i = 0; i < d; ++i) {
      const int j = r.free_joints[i];
      r.peak_torque[i] = std::max(r.peak_torque[i], std::abs(tau(i)));
      if (!L.has_torque(j)) continue;
      r.peak_torque_ratio = std::max(r.peak_torque_ratio, std::abs(tau(i)) / L.torque(j));
      const double room = L.torque(j) - std::abs(g(i));
      if (room <= 0) {
        std::ostringstream s;
        s << "healthy-joint stage: holding " << robot.joints()[j].name << " against gravity takes "
          << std::abs(g(i)) << " N m, above its torque limit " << L.torque(j) << " N m";
        refusal = s.str();
      } else {
        torque_scale_needed = std::max(torque_scale_needed, std::abs(tau(i) - g(i)) / room);
      }
    }
    dq_prev = x.segment(d, d);
    sim.step(x, tau);
    t = (k + 1) * o.dt;
    if (!x.allFinite()) {
      refusal = "healthy-joint simulation diverged at t = " + std::to_string(t);
      return r;
    }
    for (int i = 0; i < d; ++i) {
      const int j = r.free_joints[i];
      r.peak_velocity_ratio = std::max(r.peak_velocity_ratio, std::abs(x(d + i)) / L.velocity(j));
      r.peak_acceleration_ratio =
          std::max(r.peak_acceleration_ratio, std::abs(x(d + i) - dq_prev(i)) / o.dt / L.acceleration(j));
    }
  }
  record();
  r.peak_holding_torque = hold_peak.torque, r.peak_holding_time = hold_peak.time;
  r.settle_time = r.settled ? t : NAN;
  r.final_error = (target - x.head(d)).cwiseAbs().maxCoeff();
  r.q_reached = arm.full(x.data());
  return r;
}

}  // namespace

HealthyResult adjust_healthy(const Robot& robot, int locked, double lock_angle,
                             const Eigen::VectorXd& q_start, const Eigen::VectorXd& final_q,
                             const HealthyOptions& o) {
  robot.check_q(q_start, "q_start");
  robot.check_q(final_q, "final_q");
  require(std::isfinite(o.gains.omega_n) && o.gains.omega_n > 0, "omega_n: must be > 0 rad/s");
  require(std::isfinite(o.gains.zeta) && o.gains.zeta > 0, "zeta: must be > 0");
  require(std::isfinite(o.t_max) && o.t_max > 0 && o.t_max <= 1e5, "t_max: must be in (0, 1e5] s");
  require(std::isfinite(o.record_dt) && o.record_dt > 0, "record_dt: must be > 0");
  require(std::isfinite(o.dt) && o.dt > 0 && o.dt <= 0.1, "dt: must be in (0, 0.1] s");
  caps::check_count(o.t_max / o.dt, caps::kSimulationSteps, "dt", "the simulation steps t_max / dt");
  require(std::isfinite(o.limit_margin) && o.limit_margin > 0 && o.limit_margin <= 1, "limit_margin: must be in (0, 1]");
  const MotionLimits L = o.limits.n() ? o.limits : motion_limits(robot);
  require(L.n() == robot.n(), "limits: expected " + std::to_string(robot.n()) + " joints");
  double scale = 1.0;
  for (int round = 0;; ++round) {
    double need = 1;
    std::string refusal;
    HealthyResult r = run(robot, locked, lock_angle, q_start, final_q, o, L, scale, need, refusal);
    r.slowdowns = round;
    if (!refusal.empty()) {
      r.refusal = refusal;
      return r;
    }
    // Time × c scales the dynamic torque and the accelerations by 1/c², the speeds by 1/c: slow
    // down until all fit. The tracked motion can exceed its reference's rates by a little (the
    // torque is held over each control step while M and h change: about 10 % on a 1 m arm at
    // 5 ms steps, 0.5 % at 1 ms), so the simulated rates are checked as well as the torques.
    need = std::max({need, r.peak_acceleration_ratio, r.peak_velocity_ratio * r.peak_velocity_ratio});
    if (need <= 1.0 + 1e-9) return r;
    if (round >= 6) {
      std::ostringstream s;
      s << "healthy-joint stage: the limits are exceeded (peak speed " << r.peak_velocity_ratio
        << ", acceleration " << r.peak_acceleration_ratio << ", torque " << r.peak_torque_ratio
        << " of the limits) even at " << 100 * scale << " % of the acceleration limits; reduce dt";
      r.refusal = s.str();
      return r;
    }
    scale /= need * 1.02;
  }
}

}  // namespace freeswing
