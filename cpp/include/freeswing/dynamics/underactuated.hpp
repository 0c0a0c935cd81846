#pragma once
// Underactuated adjustment of the passive joint (docs/method.md §5, paper §3.2.1): controllers chosen by
// name from a registry (dynamics/controller.hpp, one file each), each driving the active joint of a ReducedModel so that the
// passive (failed) joint comes to rest at its target, where it is braked. The active joint stays
// within its speed, acceleration and torque limits; the passive joint's position limits are
// inelastic stops (a swing that reaches one is reported).
//   pd-shooting — the paper's PD on the active joint (computed torque, Kp = ωn², Kd = 2ζωn)
//                 around a minimum-time reference to the set-point q_a* within the active
//                 joint's limits; q_a* is found by a 1-D root search on the simulated settling
//                 angle of the passive joint.
//   pfl         — Spong's non-collocated partial feedback linearization: the passive joint
//                 tracks a quintic reference; refuses where |M_pa| is too weak, and lengthens the
//                 reference until the active joint keeps its limits.
#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "freeswing/core/motion_profile.hpp"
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

// The paper's PD law on the active joint, through collocated computed torque, around the
// reference `ref` (a RampProfile to the set-point within the joint's limits):
// q̈a = q̈ref + Kd(q̇ref − q̇a) + Kp(qref − qa). Allocation-free.
struct PdActiveController {
  const ReducedModel* model;
  PdGains gains;
  RampProfile ref;
  double mu;
  // The control step (> 0: the torque is held over [t, t + dt]). The feed-forward is then the
  // reference's mean acceleration over the step, so the held value integrates to the reference's
  // velocity at the next sample wherever its corners fall; the acceleration sampled at t would
  // make a corner near a sample instant switch a whole step early or late, which makes where the
  // passive joint comes to rest jump with the set-point.
  double dt = 0;
  double acceleration(const ReducedState& x, double t) const {
    double q, dq, ddq;
    ref.at(t, q, dq, ddq);
    if (dt > 0) {
      double q1, dq1, ddq1;
      ref.at(t + dt, q1, dq1, ddq1);
      ddq = (dq1 - dq) / dt;
    }
    return ddq + gains.kd() * (dq - x(2)) + gains.kp() * (q - x(0));
  }
  double torque(const ReducedState& x, double t, bool braked) const {
    return collocated_torque(*model, x, acceleration(x, t), mu, braked);
  }
};

// Quintic reference from q0 (with velocity v0 and acceleration a0) to q1 at rest over T;
// v0 = a0 = 0 is the minimum-jerk rest-to-rest profile.
struct QuinticRef {
  double q0 = 0, q1 = 0, T = 1, v0 = 0, a0 = 0;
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
  double pfl_duration = 30;          // s, duration of the pfl reference (lengthened if needed)
  double min_coupling = 0.02;        // pfl guard on |M_pa| / sqrt(M_aa M_pp)
  // The active joint's limits: speed and acceleration (rad/s, rad/s²; NaN = the robot file's,
  // or the default of core/joint_limits.hpp) and torque (N·m; 0 = none; NaN = the file's).
  double active_max_velocity = NAN, active_max_acceleration = NAN, active_max_torque = NAN;
  // References are planned at this fraction of each limit, so that tracking and integration
  // errors stay inside the limit itself.
  double limit_margin = 0.995;
  // Refuse (InputError) when the active joint would leave its position limits; pd-shooting
  // only considers set-points whose whole motion stays inside them.
  bool enforce_active_limits = true;
  // The passive joint's position limits act as inelastic stops (its velocity is lost, the
  // active joint keeps its generalized momentum); false: the limits are ignored.
  bool passive_stops = true;
  // The controller's own parameters by name (ControllerSpec::params; checked by the registry).
  std::map<std::string, double> params;
  // When the passive joint may be braked (docs/dynamics.md, "Braking in motion"):
  //   settled    pd-shooting's rest-to-rest motion: the active joint comes to rest at a set-point
  //   in-motion  pd-shooting cruises the active joint and brakes the passive one at rest while
  //              the active one still moves (then it stops within its limits)
  //   auto       settled where it reaches, else in-motion (a cyclic passive joint: in-motion at once)
  // pfl brakes where its reference ends, the active joint possibly still moving, in every mode.
  std::string brake = "auto";
};

struct Series {
  std::vector<double> t, qa, qp, dqa, dqp, tau;
  // Several active joints (ocp): every joint's angle, rate and torque per sample (row-major,
  // samples × n_all); empty otherwise. qa, dqa, tau are then the first active joint's.
  int n_all = 0;
  std::vector<double> Q, dQ, Tau;
};

// The active joint's limits actually used (resolved from PassiveOptions and the robot file).
struct ActiveLimits {
  double velocity = 0, acceleration = 0, torque = 0;  // torque 0 = none
  std::string velocity_source, acceleration_source;   // "file", "scenario", "default"
};
ActiveLimits active_limits(const ReducedModel& m, const PassiveOptions& o);

struct PassiveResult {
  std::string controller;
  // Non-empty: the controller cannot bring the passive joint to rest at the target (why: a
  // finding about this arm and state, not bad input); settled is then false and the series empty.
  std::string refusal;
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
  // The active joint against its limits, measured on the simulation (every step).
  ActiveLimits limits;
  double peak_active_speed = 0, peak_active_acceleration = 0;  // rad/s, rad/s²
  double reference_duration = NAN;   // s, of the active (pd-shooting) or passive (pfl) reference
  int slowdowns = 0;                 // re-plans at lower acceleration to meet the torque limit
  double peak_passive_speed = 0;     // rad/s (free-swinging: not commanded, reported)
  // Passive joint limit stops met by the swing (0 = none).
  int stop_hits = 0;
  double first_stop_time = NAN, stop_angle = NAN;  // s, rad
  bool brake_in_motion = false;      // pd-shooting's in-motion mode decided
  double cruise_speed = NAN;         // rad/s, its active joint's cruise speed
  double active_speed_at_brake = NAN;  // rad/s, the active joint's speed when the brake engaged
  std::vector<int> active_joints;    // ocp: every joint it moved (0-based); empty: the model's one
  Eigen::VectorXd q_final;           // ocp: the whole arm once the active joints are at rest
  std::string solver_status;         // ocp: IPOPT's status
  int solver_iterations = 0;
  double solve_seconds = NAN;        // ocp: CPU time of building and solving the NLP
  bool warm_started = false;         // ocp: from a single-joint motion
  Series series;
};

// InputError naming the field for an invalid option (adjust_passive checks them first).
void check_passive_options(const PassiveOptions& o);

// Friction actually used for options o on model m.
double friction_for(const ReducedModel& m, const PassiveOptions& o);

// Runs the named controller (find_controller) until the passive joint is braked at target and the active joint
// is at rest (or t_max). A controller that cannot returns a result with `refusal` set; InputError
// only for bad options or target. The simulation starts at the model's state at failure
// (qa0, qp0, dqa0, dqp0).
PassiveResult adjust_passive(const ReducedModel& m, double target, const PassiveOptions& o);

// True when nothing in the reduced model depends on the passive angle (M and gravity are the
// same at every qp: J1 of a fixed-base arm in orbit, an axisymmetric last link). Then the
// passive joint comes to rest at natural_rest_angle(m, mu) = qp0 + p_p(0)/μ whatever the
// active joint does, and adjust_passive refuses any other target.
bool passive_is_cyclic(const ReducedModel& m);
double natural_rest_angle(const ReducedModel& m, double mu);

// pd-shooting's inner map: where the passive joint comes to rest when the active joint is
// driven to qa_star from the model's initial state (no brake), along the minimum-time reference
// within its speed/acceleration limits (`scale` < 1 plans it at that fraction of the
// acceleration limit and √scale of the speed limit). Exposed for tests. NaN when the
// simulation does not come to rest within t_max; *left_limits (if given) tells whether the
// active joint left its limits on the way.
double settling_angle(const ReducedModel& m, double qa_star, const PassiveOptions& o, double mu,
                      bool* left_limits = nullptr, double scale = 1.0);

// pd-shooting's in-motion map: where the passive joint comes to rest (rad) while the active joint
// ramps from its state at failure to the cruise speed vc (rad/s) and holds it; NaN when it does
// not within t_max, or (*left set) when the active joint could no longer stop within its limits.
double cruise_settling_angle(const ReducedModel& m, double vc, const PassiveOptions& o, double mu,
                             bool* left = nullptr);

// The reference pd-shooting drives the active joint along (from its state at failure to rest at
// qa_star), for the limits of o scaled as in settling_angle.
RampProfile active_reference(const ReducedModel& m, double qa_star, const PassiveOptions& o, double scale = 1.0);

}  // namespace freeswing
