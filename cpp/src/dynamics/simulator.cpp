#include "freeswing/dynamics/simulator.hpp"

#include <cmath>

#include "freeswing/core/error.hpp"
#include "dynamics/rk4.hpp"

namespace freeswing {

ReducedSim::ReducedSim(const ReducedModel& model, double friction, double dt)
    : model_(model), mu_(friction), dt_(dt) {
  require(std::isfinite(friction) && friction >= 0, "friction: must be finite and >= 0");
  require(std::isfinite(dt) && dt > 0 && dt <= 0.1, "dt: must be in (0, 0.1] s");
}

ReducedState ReducedSim::derivative(const ReducedState& x, double tau, bool braked) const {
  Eigen::Matrix2d M;
  Eigen::Vector2d hg;
  const double dqp = braked ? 0.0 : x(3);
  model_.evaluate(x(0), x(1), x(2), dqp, M, hg);
  double dda, ddp;
  if (braked) {
    dda = (tau - hg(0)) / M(0, 0);
    ddp = 0.0;
  } else {
    const double ra = tau - hg(0), rp = -mu_ * dqp - hg(1);
    const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    dda = (M(1, 1) * ra - M(0, 1) * rp) / det;
    ddp = (M(0, 0) * rp - M(1, 0) * ra) / det;
  }
  ReducedState d;
  d << x(2), dqp, dda, ddp, tau * x(2), mu_ * dqp * dqp;
  return d;
}

void ReducedSim::step(ReducedState& x, double tau, bool braked) const {
  if (braked) x(3) = 0.0;
  rk4_step(x, dt_, [&](const ReducedState& y) { return derivative(y, tau, braked); });
}

ArmState LockedArmSim::derivative(const ArmState& x, const VecJ& tau) {
  const int d = arm_.dof();
  arm_.evaluate(x.data(), x.data() + d, M_, h_, g_);
  VecJ rhs = tau - h_ - g_;
  VecJ dd = M_.llt().solve(rhs);
  ArmState out(2 * d + 1);
  out.head(d) = x.segment(d, d);
  out.segment(d, d) = dd;
  out(2 * d) = tau.dot(x.segment(d, d));
  return out;
}

void LockedArmSim::step(ArmState& x, const VecJ& tau) {
  rk4_step(x, dt_, [&](const ArmState& y) { return derivative(y, tau); });
}

}  // namespace freeswing
