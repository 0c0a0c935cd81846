// pfl: Spong's non-collocated partial feedback linearization (docs/method.md §5): the passive
// joint tracks a quintic reference through the inertial coupling; refuses where |M_pa| is too
// weak or the active joint's speed runs away.
#include <cmath>
#include <memory>

#include "detail/passive_loop.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

using namespace passive;

void QuinticRef::eval(double t, double& q, double& dq, double& ddq) const {
  if (t >= T) {
    q = q1, dq = ddq = 0;
    return;
  }
  if (t <= 0) {
    q = q0, dq = v0, ddq = 0;
    return;
  }
  // q(s) = q0 + w s + a3 s³ + a4 s⁴ + a5 s⁵, s = t/T, w = v0 T: q(1) = q1, q'(1) = q''(1) = 0
  // and q''(0) = 0 give a3 = 10e + 4w, a4 = −15e − 7w, a5 = 6e + 3w with e = q1 − q0 − w.
  const double s = t / T, w = v0 * T, e = q1 - q0 - w;
  const double a3 = 10 * e + 4 * w, a4 = -15 * e - 7 * w, a5 = 6 * e + 3 * w;
  q = q0 + s * (w + s * s * (a3 + s * (a4 + s * a5)));
  dq = (w + s * s * (3 * a3 + s * (4 * a4 + s * 5 * a5))) / T;
  ddq = s * (6 * a3 + s * (12 * a4 + s * 20 * a5)) / (T * T);
}

double PflController::torque(const ReducedState& x, double t, double* coupling) const {
  Eigen::Matrix2d M;
  Eigen::Vector2d hg;
  model->evaluate(x(0), x(1), x(2), x(3), M, hg);
  double qr, dqr, ddqr;
  ref.eval(t, qr, dqr, ddqr);
  const double v = ddqr + gains.kd() * (dqr - x(3)) + gains.kp() * (qr - x(1));
  if (coupling) *coupling = coupling_ratio(M);
  const double dda = -(M(1, 1) * v + hg(1) + mu * x(3)) / M(1, 0);
  return M(0, 0) * dda + M(0, 1) * v + hg(0);
}

namespace {

class Pfl : public PassiveController {
 public:
  PassiveResult run(const ReducedModel& m, double target, const PassiveOptions& o) const override {
    const double mu = friction_for(m, o);
    PassiveResult r;
    r.controller = "pfl";
    r.friction = mu;
    // A passive joint already moving toward its target: shorten the reference so that it does
    // not overshoot (the quintic from velocity v0 is monotone while v0 T <= 2.5 (q1 - q0)).
    double T = o.pfl_duration;
    const double dist = target - m.qp0(), v0 = m.dqp0();
    if (v0 * dist > 0 && v0 * T > 2.5 * dist) T = 2.5 * dist / v0;
    PflController pfl{&m, o.gains, QuinticRef{m.qp0(), target, T, v0}, mu};
    auto refuse = [&](double c, double t, double qa, double qp) {
      throw InputError("pfl: the inertial coupling of " + jname(m.active_joint()) + " on " +
                       jname(m.passive_joint()) + " is too weak: |M_pa|/sqrt(M_aa M_pp) = " +
                       fmt(c, 3) + " < min_coupling " + fmt(o.min_coupling, 3) + " at t = " +
                       fmt(t) + " s (qa = " + fmt(qa / kRadPerDeg) + " deg, qp = " + fmt(qp / kRadPerDeg) +
                       " deg); use pd-shooting or another active joint");
    };
    // Where the passive joint's reference runs against the centrifugal torque
    // h_p ∋ −½ ∂M_aa/∂qp q̇a², the acceleration PFL asks of the active joint grows with q̇a²:
    // its speed blows up in finite time. Explain that instead of diverging.
    auto runaway_why = [&](const ReducedState& x) {
      const double h = 1e-6;
      const double dMaa = (m.mass_matrix(x(0), x(1) + h)(0, 0) - m.mass_matrix(x(0), x(1) - h)(0, 0)) / (2 * h);
      const bool against = dMaa * (target - m.qp0()) < 0;
      return std::string(against ? "; " + jname(m.passive_joint()) + " has to move toward smaller inertia "
                                   "about " + jname(m.active_joint()) + " (dM_aa/dq_p = " + fmt(dMaa, 3) +
                                   " kg m^2/rad), against the centrifugal torque -1/2 dM_aa/dq_p dq_a^2, so "
                                   "the active joint's speed runs away; use pd-shooting, a longer "
                                   "pfl_duration or another configuration"
                                 : std::string());
    };
    auto runaway = [&](double t, const ReducedState& x) {
      throw InputError("pfl: the active joint " + jname(m.active_joint()) + " runs away: |dq| = " +
                       fmt(std::abs(x(2)) / kRadPerDeg) + " deg/s > max_active_speed " +
                       fmt(o.max_active_speed / kRadPerDeg) + " deg/s at t = " + fmt(t) + " s (" +
                       jname(m.active_joint()) + " = " + fmt(x(0) / kRadPerDeg) + " deg, " +
                       jname(m.passive_joint()) + " = " + fmt(x(1) / kRadPerDeg) + " deg)" + runaway_why(x));
    };
    // With the active joint proximal, M depends on qp alone: check the whole reference first.
    r.min_coupling = INFINITY;
    if (m.active_is_proximal()) {
      for (int i = 0; i <= 200; ++i) {
        const double t = T * i / 200.0;
        double q, dq, ddq;
        pfl.ref.eval(t, q, dq, ddq);
        const double c = coupling_ratio(m.mass_matrix(m.qa0(), q));
        r.min_coupling = std::min(r.min_coupling, c);
        if (c < o.min_coupling) refuse(c, t, m.qa0(), q);
      }
    }
    double hold = 0;
    const PdGains hold_gains = o.gains;
    run_loop(
        ReducedSim(m, mu, o.dt), target, o,
        [&](const ReducedState& x, double t, bool braked) {
          if (braked) {
            const double v = hold_gains.kp() * (hold - x(0)) - hold_gains.kd() * x(2);
            return collocated_torque(m, x, v, mu, true);
          }
          double c;
          const double tau = pfl.torque(x, t, &c);
          r.min_coupling = std::min(r.min_coupling, c);
          if (c < o.min_coupling) refuse(c, t, x(0), x(1));
          if (std::abs(x(2)) > o.max_active_speed) runaway(t, x);
          if (o.enforce_active_limits && outside_limits(m, x(0)))
            refuse_limits(m, "pfl", t, x(0), x(1), runaway_why(x));
          return tau;
        },
        [&](const ReducedState& x, bool braked) {
          return braked && std::abs(x(0) - hold) < o.tol_q && std::abs(x(2)) < o.tol_v;
        },
        [&](const ReducedState& x) {
          hold = x(0);  // once the passive joint is braked, stop the active one where it is
        },
        r);
    return r;
  }
};

}  // namespace

std::unique_ptr<PassiveController> make_pfl_controller() { return std::make_unique<Pfl>(); }

}  // namespace freeswing
