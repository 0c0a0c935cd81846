#pragma once
// Underactuated adjustment of the passive joint (docs/method.md §5, paper §3.2.1): controllers chosen by
// name from a registry (dynamics/controller.hpp, one file each), each driving the active joint of a ReducedModel so that the
// passive (failed) joint comes to rest at its target, where it is braked.
//   pd-shooting — the paper's PD on the active joint (computed torque, Kp = ωn², Kd = 2ζωn);
//                 its set-point q_a* is found by a 1-D root search on the simulated settling
//                 angle of the passive joint.
//   pfl         — Spong's non-collocated partial feedback linearization: the passive joint
//                 tracks a quintic reference; refuses where |M_pa| is too weak.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "freeswing/dynamics/simulator.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

struct PdGains {
  double omega_n = 0.75;  // rad/s
  double zeta = 1.0;
  double kp() const { return omega_n * omega_n; }
  double kd() const { return 2.0 * zeta * omega_n; }
};

// Active torque that gives q̈a = v exactly on the reduced model (collocated computed torque),
// with the passive joint free (its equation eliminated) or braked.
double collocated_torque(const ReducedModel& m, const ReducedState& x, double v, double mu,
                         bool braked);

// The paper's PD law on the active joint, through collocated computed torque. Allocation-free.
struct PdActiveController {
  const ReducedModel* model;
  PdGains gains;
  double qa_star;
  double mu;
  double torque(const ReducedState& x, bool braked) const {
    const double v = gains.kp() * (qa_star - x(0)) - gains.kd() * x(2);
    return collocated_torque(*model, x, v, mu, braked);
  }
};

// Quintic reference from q0 (with velocity v0, zero acceleration) to q1 at rest over T;
// v0 = 0 is the minimum-jerk rest-to-rest profile.
struct QuinticRef {
  double q0 = 0, q1 = 0, T = 1, v0 = 0;
  void eval(double t, double& q, double& dq, double& ddq) const;
};

// Non-collocated PFL: q̈p follows v = q̈ref + Kd(q̇ref − q̇p) + Kp(qref − qp); the active
// acceleration that produces it is −(M_pp v + h_p + μq̇p)/M_pa. Allocation-free.
struct PflController {
  const ReducedModel* model;
  PdGains gains;
  QuinticRef ref;
  double mu;
  // Returns the active torque; *coupling = |M_pa| / sqrt(M_aa M_pp) at x.
  double torque(const ReducedState& x, double t, double* coupling) const;
};

struct PassiveOptions {
  std::string controller = "pd-shooting";
  PdGains gains;
  double friction = -1;              // N·m·s/rad on the passive joint; < 0: M_pp / friction_tau
  double friction_tau = 5.0;         // s, the default's coast time constant M_pp/μ
  double dt = 1e-3;                  // s
  double tol_q = 0.05 * kRadPerDeg;  // brake when |qp − qp*| < tol_q …
  double tol_v = 0.005 * kRadPerDeg; // … and |q̇p| < tol_v
  double t_max = 300;                // s
  double record_dt = 0.01;           // s between recorded samples
  double pfl_duration = 30;          // s, duration of the pfl reference
  double min_coupling = 0.02;        // pfl guard on |M_pa| / sqrt(M_aa M_pp)
  // pfl guard on the active joint's speed (rad/s): PFL's internal (active-joint) dynamics run
  // away in finite time where the centrifugal torque −½ ∂M_aa/∂qp q̇a² opposes the reference.
  double max_active_speed = 30 * kRadPerDeg;
  // Refuse (InputError) when the active joint would leave its limits; pd-shooting only
  // considers set-points whose whole motion stays inside them.
  bool enforce_active_limits = true;
};

struct Series {
  std::vector<double> t, qa, qp, dqa, dqp, tau;
};

struct PassiveResult {
  std::string controller;
  double friction = 0;               // used
  bool settled = false;              // passive braked and active at rest
  double passive_settle_time = NAN;  // s, when the brake engaged
  double active_settle_time = NAN;   // s, when the active joint came to rest (last time it moved)
  double passive_final = NAN, active_final = NAN;  // rad
  double passive_error = NAN;        // rad, final − target
  double peak_torque = 0;            // N·m, active joint
  double qa_star = NAN;              // pd-shooting set-point
  double min_coupling = NAN;         // pfl: smallest |M_pa|/sqrt(M_aa M_pp) met
  double t_end = 0;
  int shots = 0;                     // pd-shooting simulations in the root search
  Series series;
};

// Friction actually used for options o on model m.
double friction_for(const ReducedModel& m, const PassiveOptions& o);

// Runs the named controller (find_controller) until the passive joint is braked at target and the active joint
// is at rest (or t_max). The simulation starts at the model's state at failure
// (qa0, qp0, dqa0, dqp0).
PassiveResult adjust_passive(const ReducedModel& m, double target, const PassiveOptions& o);

// True when nothing in the reduced model depends on the passive angle (M and gravity are the
// same at every qp: J1 of a fixed-base arm in orbit, an axisymmetric last link). Then the
// passive joint comes to rest at natural_rest_angle(m, mu) = qp0 + p_p(0)/μ whatever the
// active joint does, and adjust_passive refuses any other target.
bool passive_is_cyclic(const ReducedModel& m);
double natural_rest_angle(const ReducedModel& m, double mu);

// pd-shooting's inner map: where the passive joint comes to rest when the active joint is
// driven to qa_star from the model's initial state (no brake). Exposed for tests. NaN when the
// simulation does not come to rest within t_max; *left_limits (if given) tells whether the
// active joint left its limits on the way.
double settling_angle(const ReducedModel& m, double qa_star, const PassiveOptions& o, double mu,
                      bool* left_limits = nullptr);

}  // namespace freeswing
