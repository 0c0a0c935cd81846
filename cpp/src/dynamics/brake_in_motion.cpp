// pd-shooting braked in motion (docs/dynamics.md, "Braking in motion"): the active joint ramps to
// a cruise speed v_c and holds it; the passive joint is braked the moment it is at rest at its
// target, while the active joint still moves, which then stops at its acceleration limit within
// its position limits. For the passive joint, μ Δq_p = p_p(0) − p_p(T) + ∫ ∂T/∂q_p dt: braked
// at T with q̇_p = 0, p_p(T) = M_pa q̇_a(T), so the cruise speed shifts where it rests, even for a
// cyclic joint (J1 of a fixed base, an axisymmetric last link) that no rest-to-rest motion moves.
// v_c is found by a 1-D root search on the simulated angle at which the passive joint comes to
// rest during the cruise.
#include <cmath>

#include "dynamics/passive_loop.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

using namespace passive;

namespace {

// The active joint's reference: from (q0, v0) at acceleration a to the speed vc, then held.
struct CruiseRef {
  double q0 = 0, v0 = 0, vc = 0, a = 1;
  double ramp() const { return std::abs(vc - v0) / a; }
  void at(double t, double& q, double& dq, double& ddq) const {
    const double tr = ramp(), s = vc >= v0 ? 1.0 : -1.0;
    if (t < tr) {
      q = q0 + v0 * t + 0.5 * s * a * t * t, dq = v0 + s * a * t, ddq = s * a;
      return;
    }
    q = q0 + v0 * tr + 0.5 * s * a * tr * tr + vc * (t - tr), dq = vc, ddq = 0;
  }
};

// PD around the reference through collocated computed torque (as PdActiveController), with the
// reference's mean acceleration over the held step.
template <class Ref>
double pd_torque(const ReducedModel& m, const PdGains& g, const Ref& ref, double mu, double dt,
                 const ReducedState& x, double t, bool braked) {
  double q, dq, ddq, q1, dq1, ddq1;
  ref.at(t, q, dq, ddq);
  ref.at(t + dt, q1, dq1, ddq1);
  const double v = (dq1 - dq) / dt + g.kd() * (dq - x(2)) + g.kp() * (q - x(0));
  return collocated_torque(m, x, v, mu, braked);
}

// The active joint can still stop within its limits from (q, dq) at acceleration a.
bool stoppable(const ReducedModel& m, double q, double dq, double a) {
  const double stop = q + dq * std::abs(dq) / (2 * a);
  return !outside_limits(m, q) && !outside_limits(m, stop);
}

}  // namespace

double cruise_settling_angle(const ReducedModel& m, double vc, const PassiveOptions& o, double mu, bool* left) {
  const ActiveLimits L = active_limits(m, o);
  const double a = o.limit_margin * L.acceleration;
  const CruiseRef ref{m.qa0(), m.dqa0(), vc, a};
  ReducedSim sim(m, mu, o.dt);
  ReducedState x = initial_state(m);
  if (left) *left = false;
  const double tr = ref.ramp();
  const long steps = static_cast<long>(std::ceil(o.t_max / o.dt));
  for (long k = 0; k < steps; ++k) {
    const double t = k * o.dt;
    sim.step(x, pd_torque(m, o.gains, ref, mu, o.dt, x, t, false), false);
    if (o.passive_stops) apply_stop(m, x);
    if (o.enforce_active_limits && !stoppable(m, x(0), x(2), a)) {
      if (left) *left = true;
      return NAN;
    }
    if (t + o.dt >= tr && std::abs(x(3)) < o.tol_v) return x(1);
    if (!x.allFinite()) break;
  }
  return NAN;
}

PassiveResult passive::pd_shooting_in_motion(const ReducedModel& m, double target, const PassiveOptions& o, double mu) {
  PassiveResult r;
  r.controller = "pd-shooting";
  r.friction = mu;
  r.brake_in_motion = true;
  const ActiveLimits L = active_limits(m, o);
  r.limits = L;
  const double vmax = o.limit_margin * L.velocity, a = o.limit_margin * L.acceleration;
  auto f = [&](double vc) {
    ++r.shots;
    return cruise_settling_angle(m, vc, o, mu, nullptr) - target;
  };
  // Scan the cruise speeds, the smallest |v_c| first, for a bracket of the target.
  const int N = 10;
  double lo = NAN, hi = NAN, flo = NAN, fhi = NAN, seen_min = INFINITY, seen_max = -INFINITY;
  double prev[2] = {NAN, NAN}, prevv[2] = {0, 0};
  const double f0 = f(0);
  prev[0] = prev[1] = f0;
  if (std::isfinite(f0)) seen_min = seen_max = f0 + target;
  bool found = std::isfinite(f0) && std::abs(f0) < 1e-9;
  if (found) lo = hi = 0, flo = fhi = f0;
  for (int i = 1; i <= N && !found; ++i) {
    for (int sd = 0; sd < 2 && !found; ++sd) {
      const double v = (sd == 0 ? 1 : -1) * vmax * i / N;
      const double fv = f(v);
      if (std::isfinite(fv)) {
        seen_min = std::min(seen_min, fv + target), seen_max = std::max(seen_max, fv + target);
        if (std::isfinite(prev[sd]) && (fv > 0) != (prev[sd] > 0)) {
          found = true;
          lo = prevv[sd], flo = prev[sd], hi = v, fhi = fv;
        }
      }
      prev[sd] = fv, prevv[sd] = v;
    }
  }
  if (!found)
    refuse("pd-shooting (braked in motion): no cruise speed of " + jname(m.active_joint()) +
                     " within +-" + fmt(vmax * kDegPerRad) + " deg/s brings " + jname(m.passive_joint()) +
                     " to rest at " + fmt(target * kDegPerRad) + " deg while it can still stop within its limits [" +
                     fmt(m.active_lower() * kDegPerRad) + ", " + fmt(m.active_upper() * kDegPerRad) + "] deg" +
                     (std::isfinite(seen_min) ? "; the passive joint comes to rest only within [" +
                                                    fmt(seen_min * kDegPerRad) + ", " + fmt(seen_max * kDegPerRad) + "] deg"
                                              : std::string()));
  double vc = lo;
  int side = 0;
  for (int it = 0; it < 100 && lo != hi; ++it) {
    vc = (lo * fhi - hi * flo) / (fhi - flo);
    const double fv = f(vc);
    if (!std::isfinite(fv) || std::abs(fv) < 1e-9 || std::abs(hi - lo) < 1e-12) break;
    if ((fv > 0) == (fhi > 0)) {
      hi = vc, fhi = fv;
      if (side == -1) flo *= 0.5;
      side = -1;
    } else {
      lo = vc, flo = fv;
      if (side == 1) fhi *= 0.5;
      side = 1;
    }
  }
  r.cruise_speed = vc;
  const CruiseRef ref{m.qa0(), m.dqa0(), vc, a};
  r.reference_duration = ref.ramp();
  RampProfile stop;
  double t_brake = 0;
  bool stopping = false;
  double t_now = 0;  // the loop's time, for the stop's end below
  struct Shifted {
    const RampProfile* p;
    double t0;
    void at(double t, double& q, double& dq, double& ddq) const { p->at(t - t0, q, dq, ddq); }
  };
  run_loop(
      ReducedSim(m, mu, o.dt), target, o,
      [&](const ReducedState& x, double t, bool braked) {
        t_now = t;
        if (braked && stopping) return pd_torque(m, o.gains, Shifted{&stop, t_brake}, mu, o.dt, x, t, true);
        return pd_torque(m, o.gains, ref, mu, o.dt, x, t, braked);
      },
      [&](const ReducedState& x, bool braked) {
        // At rest once the stop's ramp has ended: earlier, |q̇a| < tol_v can hold for a step while
        // the joint still decelerates at its limit, and the stage would end moving.
        return braked && stopping && t_now >= t_brake + stop.duration() && std::abs(x(0) - stop.end()) < o.tol_q &&
               std::abs(x(2)) < o.tol_v;
      },
      [&](const ReducedState& x) {
        t_brake = r.passive_settle_time;
        r.active_speed_at_brake = x(2);
        stop = RampProfile::plan(x(0), x(2), x(0) + x(2) * std::abs(x(2)) / (2 * a), vmax, a);
        stopping = true;
      },
      r);
  if (L.torque > 0 && r.peak_torque > L.torque)
    refuse("pd-shooting (braked in motion): the active joint " + jname(m.active_joint()) + " needs " +
                     fmt(r.peak_torque) + " N m, above its torque limit " + fmt(L.torque) + " N m");
  return r;
}

}  // namespace freeswing
