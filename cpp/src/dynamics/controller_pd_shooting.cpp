// pd-shooting: the paper's PD on the active joint (computed torque, Kp = wn^2, Kd = 2 zeta wn,
// docs/method.md §5); its set-point q_a* is found by a 1-D root search on the simulated settling
// angle of the passive joint.
#include <cmath>
#include <memory>

#include "detail/passive_loop.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

using namespace passive;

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

class PdShooting : public PassiveController {
 public:
  PassiveResult run(const ReducedModel& m, double target, const PassiveOptions& o) const override {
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
};

}  // namespace

std::unique_ptr<PassiveController> make_pd_shooting_controller() { return std::make_unique<PdShooting>(); }

}  // namespace freeswing
