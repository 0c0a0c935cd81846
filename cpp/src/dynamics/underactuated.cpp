#include "freeswing/dynamics/underactuated.hpp"

#include <cmath>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/joint_limits.hpp"

namespace freeswing {

namespace {

constexpr double kDeg = M_PI / 180.0;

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
  require(std::isnan(o.active_max_velocity) || (std::isfinite(o.active_max_velocity) && o.active_max_velocity > 0),
          "active_max_velocity: must be > 0 rad/s (NaN = the robot file's)");
  require(std::isnan(o.active_max_acceleration) ||
              (std::isfinite(o.active_max_acceleration) && o.active_max_acceleration > 0),
          "active_max_acceleration: must be > 0 rad/s^2 (NaN = the robot file's)");
  require(std::isnan(o.active_max_torque) || (std::isfinite(o.active_max_torque) && o.active_max_torque >= 0),
          "active_max_torque: must be >= 0 N m (0 = none, NaN = the robot file's)");
  require(std::isfinite(o.limit_margin) && o.limit_margin > 0 && o.limit_margin <= 1, "limit_margin: must be in (0, 1]");
  caps::check_count(o.t_max / o.dt, caps::kSimulationSteps, "dt", "the simulation steps t_max / dt");
}

// Thrown inside a controller when the active joint would exceed a rate or torque limit.
struct LimitExceeded {
  std::string what;
};

// Inelastic stop at the passive joint's position limits: the stop's impulse acts on the passive
// coordinate only, so the passive joint loses its velocity and the active joint keeps its
// generalized momentum p_a = M_aa q̇a + M_ap q̇p. Returns true if the stop acted this step.
bool apply_stop(const ReducedModel& m, ReducedState& x) {
  const double lo = m.passive_lower(), hi = m.passive_upper();
  if (x(1) >= lo && x(1) <= hi) return false;
  const double lim = x(1) > hi ? hi : lo;
  const Eigen::Matrix2d M = m.mass_matrix(x(0), lim);
  x(2) += M(0, 1) * x(3) / M(0, 0);
  x(1) = lim;
  x(3) = 0;
  return true;
}

bool outside_limits(const ReducedModel& m, double qa) {
  return qa < m.active_lower() - kLimitTolerance || qa > m.active_upper() + kLimitTolerance;
}

[[noreturn]] void refuse_limits(const ReducedModel& m, const std::string& who, double t, double qa,
                                double qp, const std::string& why) {
  throw InputError(who + ": the active joint " + jname(m.active_joint()) + " would leave its limits [" +
                   fmt(m.active_lower() / kDeg) + ", " + fmt(m.active_upper() / kDeg) +
                   "] deg at t = " + fmt(t) + " s (" + jname(m.active_joint()) + " = " + fmt(qa / kDeg) +
                   " deg, " + jname(m.passive_joint()) + " = " + fmt(qp / kDeg) + " deg)" + why);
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
  bool at_stop = false;
  r.peak_active_speed = std::abs(x(2));
  r.peak_passive_speed = std::abs(x(3));
  for (long k = 0; k < steps; ++k) {
    tau = ctl(x, t, braked);
    r.peak_torque = std::max(r.peak_torque, std::abs(tau));
    if (k % stride == 0) record(tau);
    const double dqa = x(2);
    sim.step(x, tau, braked);
    t = (k + 1) * o.dt;
    if (!braked && o.passive_stops) {
      const bool hit = apply_stop(m, x);
      if (hit && !at_stop) {
        if (r.stop_hits++ == 0) r.first_stop_time = t, r.stop_angle = x(1);
      }
      at_stop = hit || (at_stop && std::abs(x(3)) < 1e-12);
    }
    r.peak_active_speed = std::max(r.peak_active_speed, std::abs(x(2)));
    r.peak_active_acceleration = std::max(r.peak_active_acceleration, std::abs(x(2) - dqa) / o.dt);
    if (!braked) r.peak_passive_speed = std::max(r.peak_passive_speed, std::abs(x(3)));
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

RampProfile active_reference(const ReducedModel& m, double qa_star, const PassiveOptions& o, double scale) {
  const ActiveLimits L = active_limits(m, o);
  return RampProfile::plan(m.qa0(), m.dqa0(), qa_star, o.limit_margin * L.velocity * std::sqrt(scale),
                           o.limit_margin * L.acceleration * scale);
}

double settling_angle(const ReducedModel& m, double qa_star, const PassiveOptions& o, double mu,
                      bool* left_limits, double scale) {
  ReducedSim sim(m, mu, o.dt);
  PdActiveController pd{&m, o.gains, active_reference(m, qa_star, o, scale), mu, o.dt};
  ReducedState x = initial_state(m);
  if (left_limits) *left_limits = outside_limits(m, qa_star);
  const bool still_by_coast = m.gravity().isZero(0.0);
  const double T_ref = pd.ref.duration();
  const long steps = static_cast<long>(std::ceil(o.t_max / o.dt));
  for (long k = 0; k < steps; ++k) {
    const double t = k * o.dt;
    sim.step(x, pd.torque(x, t, false), false);
    if (o.passive_stops) apply_stop(m, x);
    if (left_limits && !*left_limits && outside_limits(m, x(0))) *left_limits = true;
    if (t >= T_ref && std::abs(x(0) - qa_star) < 1e-8 && std::abs(x(2)) < 1e-8) {
      // In orbit, once the active joint is still the passive one coasts down exponentially:
      // M_pp q̈p = −μ q̇p, so it travels M_pp q̇p / μ more (or stops at a limit stop first).
      if (still_by_coast) {
        const double rest = x(1) + m.mass_matrix(x(0), x(1))(1, 1) * x(3) / mu;
        return o.passive_stops ? std::clamp(rest, m.passive_lower(), m.passive_upper()) : rest;
      }
      if (std::abs(x(3)) < 1e-10) return x(1);
    }
    if (!x.allFinite()) break;
  }
  return NAN;
}

namespace {

// One root search of pd-shooting with the active joint's reference at `scale` of its limits.
PassiveResult shoot(const ReducedModel& m, double target, const PassiveOptions& o, double mu, double scale) {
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
    const double sa = settling_angle(m, qa0 + d, o, mu, lim ? &left : nullptr, scale);
    if (left) {
      any_cut = true;
      return NAN;
    }
    return sa - target;
  };
  const double f0 = f(0);  // where the passive joint comes to rest if the active one stops at once
  require(std::isfinite(f0),
          "pd-shooting: holding " + jname(m.active_joint()) + " at its angle at failure, the " +
              "motion does not come to rest within the limits and t_max");
  double d_star = 0;
  if (std::abs(f0) >= 0.1 * o.tol_q) {
    // Scan outward in both directions for the smallest move that brackets a root.
    const double step = 2 * kDeg, dmax = M_PI;
    double prev[2] = {f0, f0}, prevd[2] = {0, 0};
    bool found = false, open[2] = {true, true};
    double lo = 0, hi = 0, flo = 0, fhi = 0;
    double seen_min = f0 + target, seen_max = f0 + target;
    for (int i = 1; !found && i * step <= dmax + 1e-12; ++i) {
      for (int sd = 0; sd < 2 && !found; ++sd) {
        if (!open[sd]) continue;
        const double d = (sd == 0 ? 1 : -1) * i * step;
        if (lim && outside_limits(m, qa0 + d)) {
          open[sd] = false;  // the set-point itself is past the limit: no need to look further
          any_cut = true;
          continue;
        }
        const double fd = f(d);
        if (!std::isfinite(fd)) continue;
        seen_min = std::min(seen_min, fd + target);
        seen_max = std::max(seen_max, fd + target);
        if ((fd > 0) != (prev[sd] > 0)) {
          found = true;
          lo = prevd[sd], flo = prev[sd], hi = d, fhi = fd;
        }
        prev[sd] = fd;
        prevd[sd] = d;
      }
    }
    if (!found) {
      const ActiveLimits L = active_limits(m, o);
      throw InputError(
          "pd-shooting: no set-point of the active joint " + jname(m.active_joint()) +
          " within ±180° of " + fmt(qa0 / kDeg) + " deg" +
          (any_cut ? " and within its limits [" + fmt(m.active_lower() / kDeg) + ", " +
                         fmt(m.active_upper() / kDeg) + "] deg"
                   : std::string()) +
          " makes " + jname(m.passive_joint()) + " settle at " + fmt(target / kDeg) +
          " deg; from " + fmt(m.qp0() / kDeg) + " deg (moving at " + fmt(m.dqp0() / kDeg) +
          " deg/s) the passive joint settles only within [" + fmt(seen_min / kDeg) + ", " +
          fmt(seen_max / kDeg) + "] deg, with " + jname(m.active_joint()) + " moving at most " +
          fmt(L.velocity * std::sqrt(scale) / kDeg) + " deg/s and " + fmt(L.acceleration * scale / kDeg) +
          " deg/s^2 (a rest-to-rest move of the active joint carries the passive joint toward larger "
          "effective inertia about the active axis, M_aa - M_ap^2/M_pp, whichever way it turns)");
    }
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
  PdActiveController pd{&m, o.gains, active_reference(m, r.qa_star, o, scale), mu, o.dt};
  r.reference_duration = pd.ref.duration();
  run_loop(
      sim, target, o, [&](const ReducedState& x, double t, bool braked) { return pd.torque(x, t, braked); },
      [&](const ReducedState& x, bool) {
        return std::abs(x(0) - r.qa_star) < o.tol_q && std::abs(x(2)) < o.tol_v;
      },
      [](const ReducedState&) {}, r);
  return r;
}

// The largest gravity torque on the active joint along a run's recorded states.
double peak_gravity_torque(const ReducedModel& m, const PassiveResult& r) {
  double g = 0;
  if (m.gravity().isZero(0.0)) return 0;
  for (size_t i = 0; i < r.series.t.size(); ++i)
    g = std::max(g, std::abs(m.gravity_torque(r.series.qa[i], r.series.qp[i])(0)));
  return g;
}

// The acceleration scale that brings the active joint's peak torque within its limit: the
// dynamic part scales with the acceleration (and the squared speed, which scales alike), the
// gravity part not at all.
double torque_scale(const ReducedModel& m, const PassiveResult& r, double limit, std::string& refusal) {
  const double g = peak_gravity_torque(m, r);
  if (g >= limit) {
    refusal = "the active joint " + jname(m.active_joint()) + " needs " + fmt(g) +
              " N m to hold the arm against gravity, above its torque limit " + fmt(limit) + " N m";
    return NAN;
  }
  return 0.98 * (limit - g) / std::max(r.peak_torque - g, 1e-12);
}

PassiveResult run_pd_shooting(const ReducedModel& m, double target, const PassiveOptions& o) {
  const double mu = friction_for(m, o);
  require(mu > 0, "friction: pd-shooting needs friction > 0 on the passive joint (without it the "
                  "passive joint never comes to rest once the active one stops); use pfl");
  const ActiveLimits L = active_limits(m, o);
  double scale = 1.0;
  for (int round = 0;; ++round) {
    PassiveResult r = shoot(m, target, o, mu, scale);
    r.limits = L;
    r.slowdowns = round;
    if (L.torque <= 0 || r.peak_torque <= L.torque) return r;
    std::string refusal;
    const double c = torque_scale(m, r, L.torque, refusal);
    if (!std::isfinite(c)) throw InputError("pd-shooting: " + refusal);
    if (round >= 6)
      throw InputError("pd-shooting: the active joint " + jname(m.active_joint()) + " needs " + fmt(r.peak_torque) +
                       " N m, above its torque limit " + fmt(L.torque) + " N m, even at " + fmt(100 * scale, 3) +
                       " % of its acceleration limit");
    scale *= c;
  }
}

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
    throw InputError("pfl: the inertial coupling of " + jname(m.active_joint()) + " on " +
                     jname(m.passive_joint()) + " is too weak: |M_pa|/sqrt(M_aa M_pp) = " +
                     fmt(c, 3) + " < min_coupling " + fmt(o.min_coupling, 3) + " at t = " +
                     fmt(t) + " s (qa = " + fmt(qa / kDeg) + " deg, qp = " + fmt(qp / kDeg) +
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
                                  fmt(t) + " s, " + jname(m.active_joint()) + " = " + fmt(x(0) / kDeg) +
                                  " deg, " + jname(m.passive_joint()) + " = " + fmt(x(1) / kDeg) + " deg)" +
                                  (std::string(what) == "speed" ? runaway_why(x) : std::string())};
            };
            if (std::abs(x(2)) > v_lim) over("speed", std::abs(x(2)) / kDeg, L.velocity / kDeg, "deg/s");
            if (std::abs(dda) > a_lim) over("acceleration", std::abs(dda) / kDeg, L.acceleration / kDeg, "deg/s^2");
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
  throw InputError("pfl: " + last + ", with every reference of the passive joint up to " + fmt(T / 1.5) +
                   " s long");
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
          "its momentum changes by friction alone and it comes to rest at " + fmt(rest / kDeg) +
          " deg (angle at failure + momentum / friction) whatever the active joint does, not at the "
          "target " + fmt(target / kDeg) + " deg; lock it at " + fmt(rest / kDeg) +
          " deg or choose another active joint");
  }
  return c.run(m, target, o);
}

}  // namespace freeswing
