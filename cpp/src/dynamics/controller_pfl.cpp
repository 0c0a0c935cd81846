// pfl: Spong's non-collocated partial feedback linearization (docs/method.md §5): the passive
// joint tracks a quintic reference through the inertial coupling; refuses where |M_pa| is too
// weak, and lengthens the reference until the active joint keeps its rate and torque limits.
#include <cmath>
#include <memory>

#include "dynamics/passive_loop.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

using namespace passive;

void QuinticRef::eval(double t, double& q, double& dq, double& ddq) const {
  if (t >= T) {
    q = q1, dq = ddq = 0;
    return;
  }
  if (t <= 0) {
    q = q0, dq = v0, ddq = a0;
    return;
  }
  // q(s) = q0 + w s + ½α s² + a3 s³ + a4 s⁴ + a5 s⁵, s = t/T, w = v0 T, α = a0 T²:
  // q(1) = q1, q'(1) = q''(1) = 0 give, with E = q1 − q0 − w − ½α, V = −w − α, A = −α,
  // a3 = 10E − 4V + ½A, a4 = −15E + 7V − A, a5 = 6E − 3V + ½A.
  const double s = t / T, w = v0 * T, al = a0 * T * T;
  const double E = q1 - q0 - w - 0.5 * al, V = -w - al, A = -al;
  const double a3 = 10 * E - 4 * V + 0.5 * A, a4 = -15 * E + 7 * V - A, a5 = 6 * E - 3 * V + 0.5 * A;
  q = q0 + s * (w + s * (0.5 * al + s * (a3 + s * (a4 + s * a5))));
  dq = (w + s * (al + s * (3 * a3 + s * (4 * a4 + s * 5 * a5)))) / T;
  ddq = (al + s * (6 * a3 + s * (12 * a4 + s * 20 * a5))) / (T * T);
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

PassiveResult run_pfl(const ReducedModel& m, double target, const PassiveOptions& o) {
  const double mu = friction_for(m, o);
  const ActiveLimits L = active_limits(m, o);
  // Where the passive joint's reference runs against the centrifugal torque
  // h_p ∋ −½ ∂M_aa/∂qp q̇a², the acceleration PFL asks of the active joint grows with q̇a²:
  // its speed blows up in finite time. Explain that with the refusal.
  auto runaway_why = [&](const ReducedState& x) {
    const double h = 1e-6;
    const double dMaa = (m.mass_matrix(x(0), x(1) + h)(0, 0) - m.mass_matrix(x(0), x(1) - h)(0, 0)) / (2 * h);
    const bool against = dMaa * (target - m.qp0()) < 0;
    return std::string(against ? "; " + jname(m.passive_joint()) + " has to move toward smaller inertia "
                                 "about " + jname(m.active_joint()) + " (dM_aa/dq_p = " + fmt(dMaa, 3) +
                                 " kg m^2/rad), against the centrifugal torque -1/2 dM_aa/dq_p dq_a^2, so "
                                 "the active joint's speed runs away; use pd-shooting or another "
                                 "configuration"
                               : std::string());
  };
  auto refuse_coupling = [&](double c, double t, double qa, double qp) {
    refuse("pfl: the inertial coupling of " + jname(m.active_joint()) + " on " +
                     jname(m.passive_joint()) + " is too weak: |M_pa|/sqrt(M_aa M_pp) = " +
                     fmt(c, 3) + " < min_coupling " + fmt(o.min_coupling, 3) + " at t = " +
                     fmt(t) + " s (qa = " + fmt(qa * kDegPerRad) + " deg, qp = " + fmt(qp * kDegPerRad) +
                     " deg); use pd-shooting or another active joint");
  };
  // A passive joint already moving toward its target: shorten the reference so that it does
  // not overshoot (the quintic from velocity v0 is monotone while v0 T <= 2.5 (q1 - q0)).
  double T = o.pfl_duration;
  const double dist = target - m.qp0(), v0 = m.dqp0();
  if (v0 * dist > 0 && v0 * T > 2.5 * dist) T = 2.5 * dist / v0;
  std::string last;
  // The reference is lengthened until the active joint keeps its rate and torque limits.
  for (int attempt = 0; attempt < 7 && T <= o.t_max; ++attempt, T *= 1.5) {
    PassiveResult r;
    r.controller = "pfl";
    r.friction = mu;
    r.limits = L;
    r.reference_duration = T;
    r.slowdowns = attempt;
    // The reference starts where the passive joint is going anyway: its acceleration with the
    // active joint still, −(h_p + μ q̇p)/M_pp, so that PFL asks nothing of the active joint at t = 0.
    Eigen::Matrix2d M0;
    Eigen::Vector2d hg0;
    m.evaluate(m.qa0(), m.qp0(), m.dqa0(), v0, M0, hg0);
    const double a0 = -(hg0(1) + mu * v0) / M0(1, 1);
    PflController pfl{&m, o.gains, QuinticRef{m.qp0(), target, T, v0, a0}, mu};
    // With the active joint proximal, M depends on qp alone: check the whole reference first.
    r.min_coupling = INFINITY;
    if (m.active_is_proximal()) {
      for (int i = 0; i <= 200; ++i) {
        const double t = T * i / 200.0;
        double q, dq, ddq;
        pfl.ref.eval(t, q, dq, ddq);
        const double c = coupling_ratio(m.mass_matrix(m.qa0(), q));
        r.min_coupling = std::min(r.min_coupling, c);
        if (c < o.min_coupling) refuse_coupling(c, t, m.qa0(), q);
      }
    }
    // After the brake: the active joint stops at its acceleration limit from where it is.
    RampProfile stop;
    double t_brake = 0;
    const double v_lim = L.velocity * (1 + 1e-3), a_lim = L.acceleration * (1 + 1e-3);
    try {
      run_loop(
          ReducedSim(m, mu, o.dt), target, o,
          [&](const ReducedState& x, double t, bool braked) {
            if (braked) {
              double q, dq, ddq;
              stop.at(t - t_brake, q, dq, ddq);
              const double v = ddq + o.gains.kd() * (dq - x(2)) + o.gains.kp() * (q - x(0));
              return collocated_torque(m, x, v, mu, true);
            }
            double c;
            const double tau = pfl.torque(x, t, &c);
            r.min_coupling = std::min(r.min_coupling, c);
            if (c < o.min_coupling) refuse_coupling(c, t, x(0), x(1));
            Eigen::Matrix2d M;
            Eigen::Vector2d hg;
            m.evaluate(x(0), x(1), x(2), x(3), M, hg);
            const double dda = (M(1, 1) * (tau - hg(0)) - M(0, 1) * (-mu * x(3) - hg(1))) /
                               (M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0));
            auto over = [&](const char* what, double val, double limit, const char* unit) {
              throw LimitExceeded{std::string("the active joint ") + jname(m.active_joint()) + " would exceed its " +
                                  what + " limit " + fmt(limit) + " " + unit + " (" + fmt(val) + " at t = " +
                                  fmt(t) + " s, " + jname(m.active_joint()) + " = " + fmt(x(0) * kDegPerRad) +
                                  " deg, " + jname(m.passive_joint()) + " = " + fmt(x(1) * kDegPerRad) + " deg)" +
                                  (std::string(what) == "speed" ? runaway_why(x) : std::string())};
            };
            if (std::abs(x(2)) > v_lim) over("speed", std::abs(x(2)) * kDegPerRad, L.velocity * kDegPerRad, "deg/s");
            if (std::abs(dda) > a_lim) over("acceleration", std::abs(dda) * kDegPerRad, L.acceleration * kDegPerRad, "deg/s^2");
            if (L.torque > 0 && std::abs(tau) > L.torque) over("torque", std::abs(tau), L.torque, "N m");
            if (o.enforce_active_limits && outside_limits(m, x(0)))
              refuse_limits(m, "pfl", t, x(0), x(1), runaway_why(x));
            return tau;
          },
          [&](const ReducedState& x, bool braked) {
            return braked && t_brake >= 0 && std::abs(x(0) - stop.end()) < o.tol_q && std::abs(x(2)) < o.tol_v;
          },
          [&](const ReducedState& x) {
            t_brake = r.passive_settle_time;
            const double a = o.limit_margin * L.acceleration;
            stop = RampProfile::plan(x(0), x(2), x(0) + x(2) * std::abs(x(2)) / (2 * a), o.limit_margin * L.velocity, a);
          },
          r);
      return r;
    } catch (const LimitExceeded& e) {
      last = e.what;
    }
  }
  refuse("pfl: " + last + ", with every reference of the passive joint up to " + fmt(T / 1.5) +
                   " s long");
}

class Pfl : public PassiveController {
 public:
  PassiveResult run(const ReducedModel& m, double target, const PassiveOptions& o) const override {
    return run_pfl(m, target, o);
  }
};

}  // namespace

std::unique_ptr<PassiveController> make_pfl_controller() { return std::make_unique<Pfl>(); }

}  // namespace freeswing
