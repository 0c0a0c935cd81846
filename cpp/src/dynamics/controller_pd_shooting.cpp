// pd-shooting: the paper's PD on the active joint (computed torque, Kp = wn^2, Kd = 2 zeta wn,
// docs/method.md §5) around a minimum-time reference to the set-point q_a* within the active
// joint's limits; q_a* is found by a 1-D root search on the simulated settling angle of the
// passive joint, and the reference is slowed down until the torque stays within its limit.
#include <cmath>
#include <memory>

#include "dynamics/passive_loop.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

using namespace passive;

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
  if (!std::isfinite(f0))
    refuse("pd-shooting: holding " + jname(m.active_joint()) + " at its angle at failure, the " +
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
      refuse(
          "pd-shooting: no set-point of the active joint " + jname(m.active_joint()) +
          " within ±180° of " + fmt(qa0 * kDegPerRad) + " deg" +
          (any_cut ? " and within its limits [" + fmt(m.active_lower() * kDegPerRad) + ", " +
                         fmt(m.active_upper() * kDegPerRad) + "] deg"
                   : std::string()) +
          " makes " + jname(m.passive_joint()) + " settle at " + fmt(target * kDegPerRad) +
          " deg; from " + fmt(m.qp0() * kDegPerRad) + " deg (moving at " + fmt(m.dqp0() * kDegPerRad) +
          " deg/s) the passive joint settles only within [" + fmt(seen_min * kDegPerRad) + ", " +
          fmt(seen_max * kDegPerRad) + "] deg, with " + jname(m.active_joint()) + " moving at most " +
          fmt(L.velocity * std::sqrt(scale) * kDegPerRad) + " deg/s and " + fmt(L.acceleration * scale * kDegPerRad) +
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

PassiveResult run_pd_shooting_settled(const ReducedModel& m, double target, const PassiveOptions& o, double mu);

PassiveResult run_pd_shooting(const ReducedModel& m, double target, const PassiveOptions& o) {
  const double mu = friction_for(m, o);
  if (!(mu > 0))
    refuse("friction: pd-shooting needs friction > 0 on the passive joint (without it the "
           "passive joint never comes to rest once the active one stops); use pfl");
  if (o.brake == "in-motion" || (o.brake == "auto" && passive_is_cyclic(m)))
    return pd_shooting_in_motion(m, target, o, mu);
  if (o.brake == "settled") return run_pd_shooting_settled(m, target, o, mu);
  // auto: the paper's rest-to-rest motion where it reaches, else braked in motion.
  try {
    return run_pd_shooting_settled(m, target, o, mu);
  } catch (const Refusal& settled) {
    try {
      return pd_shooting_in_motion(m, target, o, mu);
    } catch (const Refusal& moving) {
      refuse(settled.why + "; braked in motion: " + moving.why);
    }
  }
}

PassiveResult run_pd_shooting_settled(const ReducedModel& m, double target, const PassiveOptions& o, double mu) {
  const ActiveLimits L = active_limits(m, o);
  double scale = 1.0;
  for (int round = 0;; ++round) {
    PassiveResult r = shoot(m, target, o, mu, scale);
    r.limits = L;
    r.slowdowns = round;
    if (L.torque <= 0 || r.peak_torque <= L.torque) return r;
    std::string refusal;
    const double c = torque_scale(m, r, L.torque, refusal);
    if (!std::isfinite(c)) refuse("pd-shooting: " + refusal);
    if (round >= 6)
      refuse("pd-shooting: the active joint " + jname(m.active_joint()) + " needs " + fmt(r.peak_torque) +
                       " N m, above its torque limit " + fmt(L.torque) + " N m, even at " + fmt(100 * scale, 3) +
                       " % of its acceleration limit");
    scale *= c;
  }
}

class PdShooting : public PassiveController {
 public:
  PassiveResult run(const ReducedModel& m, double target, const PassiveOptions& o) const override {
    return run_pd_shooting(m, target, o);
  }
};

}  // namespace

std::unique_ptr<PassiveController> make_pd_shooting_controller() { return std::make_unique<PdShooting>(); }

}  // namespace freeswing
