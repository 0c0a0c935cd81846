#include "freeswing/dynamics/underactuated.hpp"

#include <cmath>

#include "dynamics/passive_loop.hpp"
#include "freeswing/core/caps.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

using namespace passive;

void check_passive_options(const PassiveOptions& o) {
  require(std::isfinite(o.gains.omega_n) && o.gains.omega_n > 0, "omega_n: must be > 0 rad/s");
  require(std::isfinite(o.gains.zeta) && o.gains.zeta > 0, "zeta: must be > 0");
  require(std::isfinite(o.dt) && o.dt > 0 && o.dt <= 0.1, "dt: must be in (0, 0.1] s");
  require(std::isfinite(o.tol_q) && o.tol_q > 0, "tol_q: must be > 0");
  require(std::isfinite(o.tol_v) && o.tol_v > 0, "tol_v: must be > 0");
  require(std::isfinite(o.t_max) && o.t_max > 0 && o.t_max <= 1e5, "t_max: must be in (0, 1e5] s");
  require(std::isfinite(o.record_dt) && o.record_dt > 0, "record_dt: must be > 0");
  require(std::isfinite(o.friction_tau) && o.friction_tau > 0, "friction_tau: must be > 0 s");
  require(std::isfinite(o.friction), "friction: must be finite (negative = default)");
  require(std::isfinite(o.pfl_duration) && o.pfl_duration > 0, "pfl_duration: must be > 0 s");
  require(std::isfinite(o.min_coupling) && o.min_coupling >= 0 && o.min_coupling < 1,
          "min_coupling: must be in [0, 1)");
  require(std::isnan(o.active_max_velocity) || (std::isfinite(o.active_max_velocity) && o.active_max_velocity > 0),
          "active_max_velocity: must be > 0 rad/s (NaN = the robot file's)");
  require(std::isnan(o.active_max_acceleration) ||
              (std::isfinite(o.active_max_acceleration) && o.active_max_acceleration > 0),
          "active_max_acceleration: must be > 0 rad/s^2 (NaN = the robot file's)");
  require(std::isnan(o.active_max_torque) || (std::isfinite(o.active_max_torque) && o.active_max_torque >= 0),
          "active_max_torque: must be >= 0 N m (0 = none, NaN = the robot file's)");
  require(std::isfinite(o.limit_margin) && o.limit_margin > 0 && o.limit_margin <= 1, "limit_margin: must be in (0, 1]");
  require(o.brake == "auto" || o.brake == "settled" || o.brake == "in-motion",
          "brake: expected auto, settled or in-motion, got '" + o.brake + "'");
  caps::check_count(o.t_max / o.dt, caps::kSimulationSteps, "dt", "the simulation steps t_max / dt");
}

double collocated_torque(const ReducedModel& m, const ReducedState& x, double v, double mu,
                         bool braked) {
  Eigen::Matrix2d M;
  Eigen::Vector2d hg;
  const double dqp = braked ? 0.0 : x(3);
  m.evaluate(x(0), x(1), x(2), dqp, M, hg);
  if (braked) return M(0, 0) * v + hg(0);
  return (M(0, 0) - M(0, 1) * M(1, 0) / M(1, 1)) * v + hg(0) -
         M(0, 1) * (hg(1) + mu * dqp) / M(1, 1);
}

double friction_for(const ReducedModel& m, const PassiveOptions& o) {
  if (o.friction >= 0) return o.friction;
  const Eigen::Matrix2d M = m.mass_matrix(m.qa0(), m.qp0());
  return M(1, 1) / o.friction_tau;
}

ActiveLimits active_limits(const ReducedModel& m, const PassiveOptions& o) {
  ActiveLimits L;
  const Joint& J = m.active_joint_data();
  rate_limits(J, o.active_max_velocity, o.active_max_acceleration, L.velocity, L.acceleration,
              &L.velocity_source, &L.acceleration_source);
  if (!std::isnan(o.active_max_velocity)) L.velocity = o.active_max_velocity, L.velocity_source = "scenario";
  if (!std::isnan(o.active_max_acceleration))
    L.acceleration = o.active_max_acceleration, L.acceleration_source = "scenario";
  L.torque = std::isnan(o.active_max_torque) ? J.max_torque : o.active_max_torque;
  return L;
}

bool passive_is_cyclic(const ReducedModel& m) {
  // Nothing depends on the passive angle: M (in absolute angles) and gravity are the same for
  // every qp. Then ṗ_p = −μ q̇p exactly, so μ (qp(∞) − qp0) = p_p(0): the passive joint comes
  // to rest at the same angle whatever the active joint does (J1 of a fixed-base arm in orbit;
  // an axisymmetric last link).
  const Eigen::Matrix2d M0 = m.mass_matrix(m.qa0(), m.qp0());
  const double scale = M0.cwiseAbs().maxCoeff();
  for (int i = 1; i < 8; ++i) {
    const double qp = m.qp0() + 2 * M_PI * i / 8.0;
    if ((m.mass_matrix(m.qa0(), qp) - M0).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
    if (m.gravity_torque(m.qa0(), qp).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  }
  return true;
}

double natural_rest_angle(const ReducedModel& m, double mu) {
  const Eigen::Matrix2d M = m.mass_matrix(m.qa0(), m.qp0());
  return m.qp0() + (M(1, 0) * m.dqa0() + M(1, 1) * m.dqp0()) / mu;
}

PassiveResult adjust_passive(const ReducedModel& m, double target, const PassiveOptions& o) {
  check_passive_options(o);
  require(std::isfinite(target), "target: must be finite");
  const ControllerInfo& c = find_controller(o.controller);
  const double mu = friction_for(m, o);
  PassiveResult refused;
  refused.controller = c.spec.name;
  refused.friction = mu;
  if (mu > 0 && o.brake == "settled" && passive_is_cyclic(m)) {
    const double rest = natural_rest_angle(m, mu);
    if (std::abs(rest - target) >= o.tol_q) {
      refused.refusal =
          c.spec.name + ": " + jname(m.active_joint()) + " cannot move " +
          jname(m.passive_joint()) + ": nothing in the reduced model depends on " +
          jname(m.passive_joint()) + "'s angle (inertia and gravity are the same at every angle), so " +
          "its momentum changes by friction alone and it comes to rest at " + fmt(rest * kDegPerRad) +
          " deg (angle at failure + momentum / friction) whatever the active joint does, not at the "
          "target " + fmt(target * kDegPerRad) + " deg; lock it at " + fmt(rest * kDegPerRad) +
          " deg, brake it in motion (brake: in-motion) or choose another active joint";
      return refused;
    }
  }
  try {
    return c.make()->run(m, target, o);
  } catch (const Refusal& e) {  // a controller's finding, never an InputError (bad input passes on)
    refused.refusal = e.why;
    return refused;
  }
}

}  // namespace freeswing
