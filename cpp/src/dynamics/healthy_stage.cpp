#include "freeswing/dynamics/healthy_stage.hpp"

#include <cmath>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"

namespace freeswing {

HealthyResult adjust_healthy(const Robot& robot, int locked, double lock_angle,
                             const Eigen::VectorXd& q_start, const Eigen::VectorXd& final_q,
                             const HealthyOptions& o) {
  robot.check_q(q_start, "q_start");
  robot.check_q(final_q, "final_q");
  require(std::isfinite(o.gains.omega_n) && o.gains.omega_n > 0, "omega_n: must be > 0 rad/s");
  require(std::isfinite(o.gains.zeta) && o.gains.zeta > 0, "zeta: must be > 0");
  require(std::isfinite(o.t_max) && o.t_max > 0 && o.t_max <= 1e5, "t_max: must be in (0, 1e5] s");
  require(std::isfinite(o.record_dt) && o.record_dt > 0, "record_dt: must be > 0");
  require(std::isfinite(o.dt) && o.dt > 0, "dt: must be > 0 s");
  caps::check_count(o.t_max / o.dt, caps::kSimulationSteps, "dt", "the simulation steps t_max / dt");
  LockedArm arm(robot, locked, lock_angle, o.gravity);
  LockedArmSim sim(arm, o.dt);
  const int d = arm.dof(), n = robot.n();
  HealthyResult r;
  r.free_joints = arm.free_joints();
  r.peak_torque.assign(d, 0.0);
  ArmState x(2 * d + 1);
  VecJ target(d);
  for (int i = 0; i < d; ++i) {
    x(i) = q_start(r.free_joints[i]);
    x(d + i) = 0;
    target(i) = final_q(r.free_joints[i]);
  }
  x(2 * d) = 0;
  const long stride = std::max(1L, std::lround(o.record_dt / o.dt));
  const long steps = static_cast<long>(std::ceil(o.t_max / o.dt));
  MatJ M;
  VecJ h, g, tau(d), v(d);
  double t = 0;
  auto record = [&]() {
    r.t.push_back(t);
    const Eigen::VectorXd q = arm.full(x.data());
    r.Q.insert(r.Q.end(), q.data(), q.data() + n);
  };
  for (long k = 0; k < steps; ++k) {
    const auto e = (target - x.head(d)).eval();
    if (e.cwiseAbs().maxCoeff() < o.tol_q && x.segment(d, d).cwiseAbs().maxCoeff() < o.tol_v) {
      r.settled = true;
      break;
    }
    if (k % stride == 0) record();
    arm.evaluate(x.data(), x.data() + d, M, h, g);
    v = o.gains.kp() * e - o.gains.kd() * x.segment(d, d);
    tau = M * v + h + g;
    for (int i = 0; i < d; ++i) r.peak_torque[i] = std::max(r.peak_torque[i], std::abs(tau(i)));
    sim.step(x, tau);
    t = (k + 1) * o.dt;
    if (!x.allFinite()) throw InputError("healthy-joint simulation diverged at t = " + std::to_string(t));
  }
  record();
  r.settle_time = r.settled ? t : NAN;
  r.final_error = (target - x.head(d)).cwiseAbs().maxCoeff();
  r.q_reached = arm.full(x.data());
  return r;
}

}  // namespace freeswing
