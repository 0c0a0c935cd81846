#pragma once
// What the passive-joint controllers share (controller_*.cpp): messages, the limit checks, the
// passive joint's limit stops and the common simulation loop with its brake.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "freeswing/core/error.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing::passive {

inline std::string fmt(double x, int prec = 4) {
  std::ostringstream s;
  s.precision(prec);
  s << x;
  return s.str();
}

inline std::string jname(int i) { return "J" + std::to_string(i + 1); }

// Thrown inside a controller when the active joint would exceed a rate or torque limit.
struct LimitExceeded {
  std::string what;
};

// A controller's refusal of the target (why it cannot reach it), thrown from inside its loop and
// made PassiveResult::refusal by adjust_passive(), its one catcher. Not an InputError: that is
// for bad options only.
struct Refusal {
  std::string why;
};
[[noreturn]] inline void refuse(const std::string& why) { throw Refusal{why}; }

// Inelastic stop at the passive joint's position limits: the stop's impulse acts on the passive
// coordinate only, so the passive joint loses its velocity and the active joint keeps its
// generalized momentum p_a = M_aa q̇a + M_ap q̇p. Returns true if the stop acted this step.
inline bool apply_stop(const ReducedModel& m, ReducedState& x) {
  const double lo = m.passive_lower(), hi = m.passive_upper();
  if (x(1) >= lo && x(1) <= hi) return false;
  const double lim = x(1) > hi ? hi : lo;
  const Eigen::Matrix2d M = m.mass_matrix(x(0), lim);
  x(2) += M(0, 1) * x(3) / M(0, 0);
  x(1) = lim;
  x(3) = 0;
  return true;
}

inline bool outside_limits(const ReducedModel& m, double qa) {
  return qa < m.active_lower() - kLimitTolerance || qa > m.active_upper() + kLimitTolerance;
}

[[noreturn]] inline void refuse_limits(const ReducedModel& m, const std::string& who, double t, double qa,
                                double qp, const std::string& why) {
  refuse(who + ": the active joint " + jname(m.active_joint()) + " would leave its limits [" +
                   fmt(m.active_lower() * kDegPerRad) + ", " + fmt(m.active_upper() * kDegPerRad) +
                   "] deg at t = " + fmt(t) + " s (" + jname(m.active_joint()) + " = " + fmt(qa * kDegPerRad) +
                   " deg, " + jname(m.passive_joint()) + " = " + fmt(qp * kDegPerRad) + " deg)" + why);
}

inline ReducedState initial_state(const ReducedModel& m) {
  ReducedState x;
  x << m.qa0(), m.qp0(), m.dqa0(), m.dqp0(), 0, 0;
  return x;
}

inline double coupling_ratio(const Eigen::Matrix2d& M) {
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
      refuse(r.controller + ": the simulation became non-finite at t = " + fmt(t) +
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

// pd-shooting braked in motion (brake_in_motion.cpp).
PassiveResult pd_shooting_in_motion(const ReducedModel& m, double target, const PassiveOptions& o, double mu);

}  // namespace freeswing::passive
