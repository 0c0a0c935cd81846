#include "freeswing/dynamics/underactuated.hpp"

#include <cmath>
#include <sstream>

#include "freeswing/core/error.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

namespace {

std::string fmt(double x, int prec = 4) {
  std::ostringstream s;
  s.precision(prec);
  s << x;
  return s.str();
}

std::string jname(int i) { return "J" + std::to_string(i + 1); }

void check_options(const PassiveOptions& o) {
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
  require(o.max_active_speed > 0, "max_active_speed: must be > 0 rad/s");
}

bool outside_limits(const ReducedModel& m, double qa) {
  const double eps = 1e-9;
  return qa < m.active_lower() - eps || qa > m.active_upper() + eps;
}

[[noreturn]] void refuse_limits(const ReducedModel& m, const std::string& who, double t, double qa,
                                double qp, const std::string& why) {
  throw InputError(who + ": the active joint " + jname(m.active_joint()) + " would leave its limits [" +
                   fmt(m.active_lower() / kRadPerDeg) + ", " + fmt(m.active_upper() / kRadPerDeg) +
                   "] deg at t = " + fmt(t) + " s (" + jname(m.active_joint()) + " = " + fmt(qa / kRadPerDeg) +
                   " deg, " + jname(m.passive_joint()) + " = " + fmt(qp / kRadPerDeg) + " deg)" + why);
}

ReducedState initial_state(const ReducedModel& m) {
  ReducedState x;
  x << m.qa0(), m.qp0(), m.dqa0(), m.dqp0(), 0, 0;
  return x;
}

double coupling_ratio(const Eigen::Matrix2d& M) {
  return std::abs(M(0, 1)) / std::sqrt(M(0, 0) * M(1, 1));
}

// The common loop: controller ctl(x, t, braked) → τ; brake when the passive joint is in
// tolerance and nearly still; stop when braked and rest(x) holds, or at t_max.
template <class Ctl, class Rest, class OnBrake>
void run_loop(const ReducedSim& sim, double target, const PassiveOptions& o, Ctl&& ctl,
              Rest&& rest, OnBrake&& on_brake, PassiveResult& r) {
  const ReducedModel& m = sim.model();
  ReducedState x = initial_state(m);
  const long stride = std::max(1L, std::lround(o.record_dt / o.dt));
  const long steps = static_cast<long>(std::ceil(o.t_max / o.dt));
  bool braked = false;
  double t = 0, last_active_moving = 0;
  auto record = [&](double tau) {
    r.series.t.push_back(t);
    r.series.qa.push_back(x(0));
    r.series.qp.push_back(x(1));
    r.series.dqa.push_back(x(2));
    r.series.dqp.push_back(braked ? 0.0 : x(3));
    r.series.tau.push_back(tau);
  };
  const size_t expect = static_cast<size_t>(std::min<long>(steps / stride + 2, 2'000'000));
  for (auto* v : {&r.series.t, &r.series.qa, &r.series.qp, &r.series.dqa, &r.series.dqp, &r.series.tau})
    v->reserve(expect);
  double tau = 0;
  for (long k = 0; k < steps; ++k) {
    tau = ctl(x, t, braked);
    r.peak_torque = std::max(r.peak_torque, std::abs(tau));
    if (k % stride == 0) record(tau);
    sim.step(x, tau, braked);
    t = (k + 1) * o.dt;
    if (!braked && std::abs(x(1) - target) < o.tol_q && std::abs(x(3)) < o.tol_v) {
      braked = true;
      x(3) = 0;
      r.passive_settle_time = t;
      on_brake(x);
    }
    const bool active_rest = rest(x, braked);
    if (!active_rest) last_active_moving = t;
    if (braked && active_rest) {
      r.settled = true;
      break;
    }
    if (!x.allFinite())
      throw InputError(r.controller + ": the simulation became non-finite at t = " + fmt(t) +
                       " s (last torque " + fmt(tau) + " N m); reduce dt");
    if (o.enforce_active_limits && outside_limits(m, x(0)))
      refuse_limits(m, r.controller, t, x(0), x(1), "");
  }
  record(tau);
  r.t_end = t;
  r.active_settle_time = last_active_moving;
  r.passive_final = x(1);
  r.active_final = x(0);
  r.passive_error = x(1) - target;
}

PassiveResult run_pd_shooting(const ReducedModel& m, double target, const PassiveOptions& o);
PassiveResult run_pfl(const ReducedModel& m, double target, const PassiveOptions& o);

}  // namespace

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

double friction_for(const ReducedModel& m, const PassiveOptions& o) {
  if (o.friction >= 0) return o.friction;
  const Eigen::Matrix2d M = m.mass_matrix(m.qa0(), m.qp0());
  return M(1, 1) / o.friction_tau;
}

double settling_angle(const ReducedModel& m, double qa_star, const PassiveOptions& o, double mu,
                      bool* left_limits) {
  ReducedSim sim(m, mu, o.dt);
  PdActiveController pd{&m, o.gains, qa_star, mu};
  ReducedState x = initial_state(m);
  if (left_limits) *left_limits = outside_limits(m, qa_star);
  const bool still_by_coast = m.gravity().isZero(0.0);
  const long steps = static_cast<long>(std::ceil(o.t_max / o.dt));
  for (long k = 0; k < steps; ++k) {
    sim.step(x, pd.torque(x, false), false);
    if (left_limits && !*left_limits && outside_limits(m, x(0))) *left_limits = true;
    if (std::abs(x(0) - qa_star) < 1e-8 && std::abs(x(2)) < 1e-8) {
      // In orbit, once the active joint is still the passive one coasts down exponentially:
      // M_pp q̈p = −μ q̇p, so it travels M_pp q̇p / μ more.
      if (still_by_coast) return x(1) + m.mass_matrix(x(0), x(1))(1, 1) * x(3) / mu;
      if (std::abs(x(3)) < 1e-10) return x(1);
    }
    if (!x.allFinite()) break;
  }
  return NAN;
}

namespace {

PassiveResult run_pd_shooting(const ReducedModel& m, double target, const PassiveOptions& o) {
  const double mu = friction_for(m, o);
  require(mu > 0, "friction: pd-shooting needs friction > 0 on the passive joint (without it the "
                  "passive joint never comes to rest once the active one stops); use pfl");
  PassiveResult r;
  r.controller = "pd-shooting";
  r.friction = mu;
  const double qa0 = m.qa0();
  const bool lim = o.enforce_active_limits;
  // Set-points whose motion leaves the active joint's limits are not admissible (NaN).
  bool any_cut = false;
  auto f = [&](double d) -> double {
    ++r.shots;
    bool left = false;
    const double sa = settling_angle(m, qa0 + d, o, mu, lim ? &left : nullptr);
    if (left) {
      any_cut = true;
      return NAN;
    }
    return sa - target;
  };
  const double f0 = f(0);  // where the passive joint comes to rest if the active one holds still
  require(std::isfinite(f0),
          "pd-shooting: holding " + jname(m.active_joint()) + " at its angle at failure, the " +
              "motion does not come to rest within the limits and t_max");
  double d_star = 0;
  if (std::abs(f0) >= 0.1 * o.tol_q) {
    // Scan outward in both directions for the smallest move that brackets a root.
    const double step = 2 * kRadPerDeg, dmax = M_PI;
    double prev[2] = {f0, f0}, prevd[2] = {0, 0};
    bool found = false, open[2] = {true, true};
    double lo = 0, hi = 0, flo = 0, fhi = 0;
    double seen_min = f0 + target, seen_max = f0 + target;
    for (int i = 1; !found && i * step <= dmax + 1e-12; ++i) {
      for (int s = 0; s < 2 && !found; ++s) {
        if (!open[s]) continue;
        const double d = (s == 0 ? 1 : -1) * i * step;
        if (lim && outside_limits(m, qa0 + d)) {
          open[s] = false;  // the set-point itself is past the limit: no need to look further
          any_cut = true;
          continue;
        }
        const double fd = f(d);
        if (!std::isfinite(fd)) continue;
        seen_min = std::min(seen_min, fd + target);
        seen_max = std::max(seen_max, fd + target);
        if ((fd > 0) != (prev[s] > 0)) {
          found = true;
          lo = prevd[s], flo = prev[s], hi = d, fhi = fd;
        }
        prev[s] = fd;
        prevd[s] = d;
      }
    }
    if (!found)
      throw InputError(
          "pd-shooting: no set-point of the active joint " + jname(m.active_joint()) +
          " within ±180° of " + fmt(qa0 / kRadPerDeg) + " deg" +
          (any_cut ? " and within its limits [" + fmt(m.active_lower() / kRadPerDeg) + ", " +
                         fmt(m.active_upper() / kRadPerDeg) + "] deg"
                   : std::string()) +
          " makes " + jname(m.passive_joint()) + " settle at " + fmt(target / kRadPerDeg) +
          " deg; from " + fmt(m.qp0() / kRadPerDeg) + " deg (moving at " + fmt(m.dqp0() / kRadPerDeg) +
          " deg/s) the passive joint settles only within [" + fmt(seen_min / kRadPerDeg) + ", " +
          fmt(seen_max / kRadPerDeg) +
          "] deg (a rest-to-rest move of the active joint carries the passive joint toward larger "
          "effective inertia about the active axis, M_aa - M_ap^2/M_pp, whichever way it turns)");
    // Illinois regula falsi on [lo, hi].
    int side = 0;
    for (int it = 0; it < 100; ++it) {
      const double d = (lo * fhi - hi * flo) / (fhi - flo);
      const double fd = f(d);
      d_star = d;
      if (!std::isfinite(fd) || std::abs(fd) < 1e-9 || std::abs(hi - lo) < 1e-12) break;
      if ((fd > 0) == (fhi > 0)) {
        hi = d, fhi = fd;
        if (side == -1) flo *= 0.5;
        side = -1;
      } else {
        lo = d, flo = fd;
        if (side == 1) fhi *= 0.5;
        side = 1;
      }
    }
  }
  r.qa_star = qa0 + d_star;
  ReducedSim sim(m, mu, o.dt);
  PdActiveController pd{&m, o.gains, r.qa_star, mu};
  run_loop(
      sim, target, o, [&](const ReducedState& x, double, bool braked) { return pd.torque(x, braked); },
      [&](const ReducedState& x, bool) {
        return std::abs(x(0) - r.qa_star) < o.tol_q && std::abs(x(2)) < o.tol_v;
      },
      [](const ReducedState&) {}, r);
  return r;
}

PassiveResult run_pfl(const ReducedModel& m, double target, const PassiveOptions& o) {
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

}  // namespace

const std::vector<ControllerInfo>& controllers() {
  static const std::vector<ControllerInfo> v = {
      {"pd-shooting",
       "the paper's PD (computed torque, Kp = wn^2, Kd = 2 zeta wn) on the active joint; its "
       "set-point is found by a root search on the passive joint's simulated settling angle",
       &run_pd_shooting},
      {"pfl",
       "Spong's non-collocated partial feedback linearization: the passive joint tracks a quintic "
       "reference through the inertial coupling; refuses where |M_pa| is too weak",
       &run_pfl},
  };
  return v;
}

const ControllerInfo& controller(const std::string& name) {
  std::string names;
  for (const auto& c : controllers()) {
    if (name == c.name) return c;
    names += (names.empty() ? "" : ", ") + std::string(c.name);
  }
  throw InputError("controller: unknown '" + name + "' (choose one of: " + names + ")");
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
  check_options(o);
  require(std::isfinite(target), "target: must be finite");
  const ControllerInfo& c = controller(o.controller);
  const double mu = friction_for(m, o);
  if (mu > 0 && passive_is_cyclic(m)) {
    const double rest = natural_rest_angle(m, mu);
    if (std::abs(rest - target) >= o.tol_q)
      throw InputError(
          std::string(c.name) + ": " + jname(m.active_joint()) + " cannot move " +
          jname(m.passive_joint()) + ": nothing in the reduced model depends on " +
          jname(m.passive_joint()) + "'s angle (inertia and gravity are the same at every angle), so " +
          "its momentum changes by friction alone and it comes to rest at " + fmt(rest / kRadPerDeg) +
          " deg (angle at failure + momentum / friction) whatever the active joint does, not at the "
          "target " + fmt(target / kRadPerDeg) + " deg; lock it at " + fmt(rest / kRadPerDeg) +
          " deg or choose another active joint");
  }
  return c.run(m, target, o);
}

}  // namespace freeswing
