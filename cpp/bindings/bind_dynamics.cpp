// freeswing._core: ReducedModel (reconfigure), the underactuated passive-joint stage, the
// healthy-joint stage and the controller registry.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>

#include <kdl/chaindynparam.hpp>

#include "arrays.hpp"
#include "freeswing/dynamics/controller.hpp"
#include "freeswing/dynamics/healthy_stage.hpp"
#include "freeswing/core/indices.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/dynamics/underactuated.hpp"
#include "freeswing/pipeline/adjustment.hpp"
#include "freeswing/pipeline/treatment_report.hpp"
#include "freeswing/dynamics/adjustment_json.hpp"
#include "bindings.hpp"
#include "typed.hpp"

namespace freeswing::py {
JointMask parse_locked(const Robot& r, const pyb::handle& obj, const std::string& arg);
}

using namespace freeswing;
using namespace freeswing::py;

namespace {

Eigen::VectorXd config(const Robot& r, const pyb::handle& q, const std::string& arg) {
  Batch b = as_batch(q, r.n(), arg);
  require(b.single, arg + ": expected one configuration of shape (" + std::to_string(r.n()) + ",)");
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(b.data(), r.n());
  r.check_q(v, arg);
  return v;
}

// An active-joint argument as ActiveSpec text: a string, or a list of joints (names or 1-based).
std::string active_text(const pyb::object& v) {
  if (!(pyb::isinstance<pyb::list>(v) || pyb::isinstance<pyb::tuple>(v))) {
    require(pyb::isinstance<pyb::str>(v), "active: expected auto, front, back, a joint 'J3' or a list of joints");
    return v.cast<std::string>();
  }
  std::string s = "[";
  for (auto x : v) s += (s.size() > 1 ? ", " : "") + pyb::str(x).cast<std::string>();
  return s + "]";
}

// LimitOverrides as the dict the setter takes (degrees; None when nothing is overridden).
pyb::object limit_overrides_dict(const LimitOverrides& L) {
  if (L.max_velocity.empty() && L.max_acceleration.empty() && L.brake_torque.empty()) return pyb::none();
  pyb::dict d;
  auto deg = [](const std::vector<double>& v) {
    std::vector<double> out;
    for (double x : v) out.push_back(x * kDegPerRad);
    return out;
  };
  if (!L.max_velocity.empty()) d["max_velocity_deg_s"] = deg(L.max_velocity);
  if (!L.max_acceleration.empty()) d["max_acceleration_deg_s2"] = deg(L.max_acceleration);
  if (!L.brake_torque.empty()) d["brake_torque_nm"] = L.brake_torque;
  return std::move(d);
}

}  // namespace

namespace freeswing::py {

std::vector<std::string> link_names(const std::vector<int>& v) {
  std::vector<std::string> s;
  for (int i : v) s.push_back("L" + std::to_string(i + 1));
  return s;
}

void check_finite(std::initializer_list<double> v, const char* what) {
  for (double x : v) require(std::isfinite(x), std::string(what) + ": must be finite");
}

pyb::array_t<double> arr(const std::vector<double>& v) { return pyb::array_t<double>(v.size(), v.data()); }


// A series field: a 1-D numpy array (a copy), read-only like every result field.
template <class C, class T>
void series_field(C& c, const char* name, std::vector<double> T::*f, const char* doc) {
  c.def_property_readonly(name, [f](const T& s) { return arr(s.*f); }, doc);
}

// The gains as flat fields too, so that `omega_n=` and `zeta=` work as keyword overrides.
template <class C, class O>
void gain_fields(C& c) {
  c.def_property("omega_n", [](const O& o) { return o.gains.omega_n; }, [](O& o, double v) { o.gains.omega_n = v; },
                 "rad/s, natural frequency of the PD (= gains.omega_n)");
  c.def_property("zeta", [](const O& o) { return o.gains.zeta; }, [](O& o, double v) { o.gains.zeta = v; },
                 "damping ratio of the PD (= gains.zeta)");
}

}  // namespace

void bind_dynamics(pybind11::module_& m) {
  auto body = pyb::class_<BodyInertia>(m, "BodyInertia", "Mass (kg), COM (m) and inertia about the COM (kg m^2) of a body.")
      .def_readwrite("mass", &BodyInertia::mass)
      .def_readwrite("com", &BodyInertia::com)
      .def_readwrite("inertia", &BodyInertia::inertia);
  typed(body, {"mass", "com"});

  auto gains = pyb::class_<PdGains>(m, "PdGains", "PD gains Kp = omega_n^2, Kd = 2 zeta omega_n.")
      .def_readwrite("omega_n", &PdGains::omega_n, "rad/s")
      .def_readwrite("zeta", &PdGains::zeta)
      .def_property_readonly("kp", &PdGains::kp)
      .def_property_readonly("kd", &PdGains::kd);
  typed_options<PdGains>(gains, {"omega_n", "zeta"});

  auto popt = pyb::class_<PassiveOptions>(m, "PassiveOptions", "Options of the underactuated (passive-joint) stage.")
      .def_readwrite("controller", &PassiveOptions::controller, "a registered controller (freeswing.controllers())")
      .def_readwrite("gains", &PassiveOptions::gains);
  gain_fields<decltype(popt), PassiveOptions>(popt);
  popt.def_property("friction",
                    [](const PassiveOptions& o) -> pyb::object { return o.friction < 0 ? pyb::none() : pyb::cast(o.friction); },
                    [](PassiveOptions& o, const pyb::object& v) {
                      if (v.is_none()) { o.friction = -1; return; }
                      const double f = v.cast<double>();
                      require(std::isfinite(f) && f >= 0, "friction: must be finite and >= 0 N m s/rad (None: M_pp / friction_tau)");
                      o.friction = f;
                    }, "N m s/rad on the passive joint; None = M_pp / friction_tau")
      .def_readwrite("friction_tau", &PassiveOptions::friction_tau, "s, the default friction's coast time constant")
      .def_readwrite("dt", &PassiveOptions::dt, "s, RK4 step")
      .def_readwrite("tol_q", &PassiveOptions::tol_q, "rad: brake when |qp - target| < tol_q ...")
      .def_readwrite("tol_v", &PassiveOptions::tol_v, "rad/s: ... and |dqp| < tol_v")
      .def_readwrite("t_max", &PassiveOptions::t_max, "s")
      .def_readwrite("record_dt", &PassiveOptions::record_dt, "s between recorded samples")
      .def_readwrite("pfl_duration", &PassiveOptions::pfl_duration, "s, duration of the pfl reference")
      .def_readwrite("min_coupling", &PassiveOptions::min_coupling, "pfl guard on |M_pa| / sqrt(M_aa M_pp)")
      .def_readwrite("active_max_velocity", &PassiveOptions::active_max_velocity,
                     "rad/s, the active joint's speed limit (NaN = the robot file's or the default)")
      .def_readwrite("active_max_acceleration", &PassiveOptions::active_max_acceleration,
                     "rad/s^2, its acceleration limit (NaN = the robot file's or the default)")
      .def_readwrite("active_max_torque", &PassiveOptions::active_max_torque,
                     "N m, its torque limit (0 = none, NaN = the robot file's)")
      .def_readwrite("limit_margin", &PassiveOptions::limit_margin, "references are planned at this fraction of each limit")
      .def_readwrite("enforce_active_limits", &PassiveOptions::enforce_active_limits,
                     "refuse motions that take the active joint out of its position limits")
      .def_readwrite("passive_stops", &PassiveOptions::passive_stops,
                     "the passive joint's position limits act as inelastic stops")
      .def_readwrite("brake", &PassiveOptions::brake,
                     "auto (rest to rest where it reaches, else braked in motion), settled or in-motion")
      .def_readwrite("params", &PassiveOptions::params,
                     "the controller's own parameters by name (assign a dict; freeswing.controller_specs())");
  typed_options<PassiveOptions>(popt, {"controller", "omega_n", "zeta", "friction", "dt", "t_max"});
  with_json<PassiveOptions>(popt);

  auto series = pyb::class_<Series>(m, "Series", "Recorded samples of the passive-joint stage (rad, rad/s, N m).");
  series_field(series, "t", &Series::t, "s");
  series_field(series, "qa", &Series::qa, "active joint angle (rad)");
  series_field(series, "qp", &Series::qp, "passive joint angle (rad)");
  series_field(series, "dqa", &Series::dqa, "rad/s");
  series_field(series, "dqp", &Series::dqp, "rad/s (0 once braked)");
  series_field(series, "tau", &Series::tau, "active joint torque (N m)");
  typed(series, {"t"});

  auto alim = pyb::class_<ActiveLimits>(m, "ActiveLimits", "The active joint's limits as used (rad/s, rad/s^2, N m; torque 0 = none).");
  readonly(alim, FS_FIELD(ActiveLimits, velocity, "rad/s"),
           FS_FIELD(ActiveLimits, acceleration, "rad/s^2"),
           FS_FIELD(ActiveLimits, torque, "N m (0 = none)"),
           FS_FIELD(ActiveLimits, velocity_source, "file, scenario or default"),
           FS_FIELD(ActiveLimits, acceleration_source, "file, scenario or default"));
  typed(alim, {"velocity", "acceleration", "torque"});

  auto pres = pyb::class_<PassiveResult>(m, "PassiveResult", "The underactuated stage's outcome and its time series.");
  readonly(pres, FS_FIELD(PassiveResult, controller),
           FS_FIELD(PassiveResult, refusal, "why the controller cannot bring the passive joint to rest at the target; empty when it can"),
           FS_FIELD(PassiveResult, friction, "N m s/rad, as used"),
           FS_FIELD(PassiveResult, settled, "passive joint braked and active joint at rest"),
           FS_FIELD(PassiveResult, passive_settle_time, "s, when the brake engaged"),
           FS_FIELD(PassiveResult, active_settle_time, "s, when the active joint came to rest"),
           FS_FIELD(PassiveResult, passive_final, "rad"),
           FS_FIELD(PassiveResult, active_final, "rad"),
           FS_FIELD(PassiveResult, passive_error, "rad, final - target"),
           FS_FIELD(PassiveResult, peak_torque, "N m, active joint"),
           FS_FIELD(PassiveResult, qa_star, "rad, pd-shooting's set-point"),
           FS_FIELD(PassiveResult, min_coupling, "pfl: smallest |M_pa|/sqrt(M_aa M_pp) met"),
           FS_FIELD(PassiveResult, t_end, "s"),
           FS_FIELD(PassiveResult, shots, "pd-shooting simulations in the root search"),
           FS_FIELD(PassiveResult, limits, "the active joint's limits as used"),
           FS_FIELD(PassiveResult, peak_active_speed, "rad/s, on the simulation (every step)"),
           FS_FIELD(PassiveResult, peak_active_acceleration, "rad/s^2"),
           FS_FIELD(PassiveResult, reference_duration, "s, of the active (pd-shooting) or passive (pfl) reference"),
           FS_FIELD(PassiveResult, slowdowns, "re-plans at lower acceleration to meet the torque limit"),
           FS_FIELD(PassiveResult, peak_passive_speed, "rad/s (not commanded, reported)"),
           FS_FIELD(PassiveResult, stop_hits, "passive joint limit stops met by the swing"),
           FS_FIELD(PassiveResult, first_stop_time, "s"),
           FS_FIELD(PassiveResult, stop_angle, "rad"),
           FS_FIELD(PassiveResult, brake_in_motion, "pd-shooting braked the passive joint in motion"),
           FS_FIELD(PassiveResult, cruise_speed, "rad/s, the active joint's cruise speed (in motion)"),
           FS_FIELD(PassiveResult, active_speed_at_brake, "rad/s, when the brake engaged"),
           FS_FIELD(PassiveResult, active_joints, "ocp: the 0-based joints it moved at once"),
           FS_FIELD(PassiveResult, solver_status, "ocp: IPOPT's return status"),
           FS_FIELD(PassiveResult, solver_iterations, "ocp: IPOPT iterations"),
           FS_FIELD(PassiveResult, solve_seconds, "ocp: CPU s of building and solving the NLP"),
           FS_FIELD(PassiveResult, warm_started, "ocp: warm-started from a single-joint motion"),
           FS_FIELD(PassiveResult, series));
  typed(pres, {"controller", "settled", "passive_final", "passive_settle_time", "active_final", "peak_torque"});
  with_json<PassiveResult>(pres);

  auto hopt = pyb::class_<HealthyOptions>(m, "HealthyOptions", "Options of the healthy-joint stage.")
      .def_readwrite("gains", &HealthyOptions::gains);
  gain_fields<decltype(hopt), HealthyOptions>(hopt);
  hopt.def_readwrite("dt", &HealthyOptions::dt, "s, RK4 step")
      .def_readwrite("tol_q", &HealthyOptions::tol_q, "rad: done when every |e| < tol_q ...")
      .def_readwrite("tol_v", &HealthyOptions::tol_v, "rad/s: ... and every |dq| < tol_v")
      .def_readwrite("t_max", &HealthyOptions::t_max, "s")
      .def_readwrite("record_dt", &HealthyOptions::record_dt, "s between recorded samples")
      .def_readwrite("gravity", &HealthyOptions::gravity, "m/s^2, base frame (zero in orbit)")
      .def_readwrite("limits", &HealthyOptions::limits, "empty (MotionLimits()): the robot's (motion_limits(robot))")
      .def_readwrite("limit_margin", &HealthyOptions::limit_margin, "the reference is planned at this fraction of each limit")
      .def_readwrite("excursion_from", &HealthyOptions::excursion_from,
                     "m, the point the end-effector excursion is measured from (NaN: FK of q_start)");
  typed_options<HealthyOptions>(hopt, {"omega_n", "zeta", "dt", "t_max"});
  with_json<HealthyOptions>(hopt);

  // Both stages' options (freeswing.adjust(..., options=)): every AdjustmentOptions field a
  // Python caller sets, one line each (a new C++ field gets its line here; `collision` is given
  // by the treatment, not from Python). Setters check what the core takes as given.
  auto aopt = pyb::class_<AdjustmentOptions>(m, "AdjustmentOptions",
                                             "Options of both adjustment stages (freeswing.adjust(..., options=)): "
                                             "the passive stage's in `passive`, the choice of active joint, the bands, "
                                             "gravity, the scenario's limits and the excursion bound.");
  aopt.def_readwrite("passive", &AdjustmentOptions::passive,
                     "PassiveOptions: controller, gains, friction, dt, t_max, brake, params, ...")
      .def_property("active", [](const AdjustmentOptions& o) { return o.active.text(); },
                    [](AdjustmentOptions& o, const pyb::object& v) { o.active = parse_active_spec(active_text(v)); },
                    "auto, front, back, a joint 'J3', several at once ['J3', 'J5'] (or '[J3, J5]'), or 'all'")
      .def_readwrite("other_controllers", &AdjustmentOptions::other_controllers,
                     "a controller that reaches with no joint hands over to the next registered one")
      .def_property("band_samples", [](const AdjustmentOptions& o) { return o.band_samples; },
                    [](AdjustmentOptions& o, int v) {
                      require(v == 0 || v >= 2, "band_samples: must be 0 (none) or >= 2");
                      o.band_samples = v; },
                    "set-points per healthy joint for the result's reachable bands (0: none)")
      .def_property("gravity", [](const AdjustmentOptions& o) { return Eigen::Vector3d(o.gravity); },
                    [](AdjustmentOptions& o, const pyb::object& v) { o.gravity = gravity_vec(v); },
                    "m/s^2, base frame (None or zero: orbit)")
      .def_property("limits", [](const AdjustmentOptions& o) { return limit_overrides_dict(o.limits); },
                    [](AdjustmentOptions& o, const pyb::object& v) { o.limits = limit_overrides(v, 0); },
                    "the scenario's {max_velocity_deg_s, max_acceleration_deg_s2} (one value or one per joint; "
                    "None: the robot file's and the defaults)")
      .def_readwrite("healthy_tol_q", &AdjustmentOptions::healthy_tol_q, "rad, the healthy stage's settling tolerance")
      .def_readwrite("healthy_record_dt", &AdjustmentOptions::healthy_record_dt, "s between the healthy stage's samples")
      .def_property("max_ee_excursion",
                    [](const AdjustmentOptions& o) -> pyb::object {
                      return std::isinf(o.max_ee_excursion) ? pyb::none() : pyb::cast(o.max_ee_excursion); },
                    [](AdjustmentOptions& o, const pyb::object& v) {
                      if (v.is_none()) { o.max_ee_excursion = INFINITY; return; }
                      const double x = v.cast<double>();
                      require(std::isfinite(x) && x > 0, "max_ee_excursion: must be > 0 m (None: no bound)");
                      o.max_ee_excursion = x; },
                    "m: a healthy-joint motion taking the end-effector farther from its pose at failure is "
                    "infeasible (None: no bound)");
  typed_options<AdjustmentOptions>(aopt, {"active", "band_samples", "max_ee_excursion"});

  auto hres = pyb::class_<HealthyResult>(m, "HealthyResult", "The healthy-joint stage's outcome and its time series.");
  readonly(hres, FS_FIELD(HealthyResult, refusal, "why the motion cannot be flown within the limits; empty when it can"),
           FS_FIELD(HealthyResult, settled),
           FS_FIELD(HealthyResult, settle_time, "s"),
           FS_FIELD(HealthyResult, final_error, "rad, max |q - final_q| over the healthy joints at the end"),
           FS_FIELD(HealthyResult, q_reached, "rad, the full configuration at the end"),
           FS_FIELD(HealthyResult, peak_torque, "N m per healthy joint (order of free_joints)"),
           FS_FIELD(HealthyResult, free_joints, "0-based"),
           FS_FIELD(HealthyResult, motion, "rad, commanded joint motion (short way; 0 for the locked joint)"),
           FS_FIELD(HealthyResult, duration, "s, of the reference"),
           FS_FIELD(HealthyResult, slowdowns, "re-plans at lower acceleration to meet the torque limits"),
           FS_FIELD(HealthyResult, peak_velocity_ratio, "max over joints of |dq|/v_max"),
           FS_FIELD(HealthyResult, peak_acceleration_ratio, "max over joints of |ddq|/a_max"),
           FS_FIELD(HealthyResult, peak_torque_ratio, "max over joints of |tau|/tau_max (NaN: none given)"),
           FS_FIELD(HealthyResult, max_ee_excursion, "m, from excursion_from"),
           FS_FIELD(HealthyResult, peak_holding_torque,
                    "N m, the largest torque the locked joint's brake holds (its row of the whole arm's inverse "
                    "dynamics, every simulation step)"),
           FS_FIELD(HealthyResult, peak_holding_time, "s, when"));
  hres.def_property_readonly("excursion", [](const HealthyResult& h) { return arr(h.excursion); },
                             "m, recorded end-effector distance from excursion_from")
      .def_property_readonly("t", [](const HealthyResult& h) { return arr(h.t); }, "s, recorded times")
      .def_property_readonly("Q", [](const HealthyResult& h) {
            const pyb::ssize_t T = h.t.size(), n = T ? pyb::ssize_t(h.Q.size() / T) : h.q_reached.size();
            DArray Q = new_array({T, n});
            std::copy(h.Q.begin(), h.Q.end(), Q.mutable_data());
            return Q; },
          "rad, recorded full configurations (len(t), n)");
  typed(hres, {"settled", "settle_time", "final_error", "q_reached"});
  with_json<HealthyResult>(hres);

  auto table = pyb::class_<SeriesTable>(m, "SeriesTable",
                                        "A time series as its CSV file holds it: named columns (units in the "
                                        "names, e.g. t_s, J1_deg), values (rows, columns).");
  readonly(table, FS_FIELD(SeriesTable, name, "its file's name, e.g. adjust_passive.csv"),
           FS_FIELD(SeriesTable, columns));
  table.def_property_readonly("values", [](const SeriesTable& t) {
            const pyb::ssize_t w = t.columns.size(), rows = w ? t.values.size() / w : 0;
            DArray a = new_array({rows, w});
            std::copy(t.values.begin(), t.values.end(), a.mutable_data());
            return a; }, "(rows, columns)")
      .def("column", [](const SeriesTable& t, const std::string& c) {
            const auto it = std::find(t.columns.begin(), t.columns.end(), c);
            if (it == t.columns.end()) {
              std::string all;
              for (const auto& x : t.columns) all += (all.empty() ? "" : ", ") + x;
              throw InputError(t.name + ": no column '" + c + "' (columns: " + all + ")");
            }
            const pyb::ssize_t w = t.columns.size(), rows = w ? t.values.size() / w : 0, k = it - t.columns.begin();
            DArray a = new_array({rows});
            for (pyb::ssize_t i = 0; i < rows; ++i) a.mutable_data()[i] = t.values[i * w + k];
            return a; }, pyb::arg("name"), "One column, (rows,).");
  typed(table, {"name", "columns", "values"});

  auto band = pyb::class_<ActiveJointBand>(m, "ActiveJointBand",
                                           "The lock angles one healthy joint, as the active one, can bring the passive "
                                           "joint to rest at.");
  band.def_property_readonly("active_joint", [](const ActiveJointBand& b) { return band_label(b); },
                             "J3, or J2+J3+... for the band of several joints moved at once");
  readonly(band, FS_FIELD(ActiveJointBand, joint, "0-based"),
           FS_FIELD(ActiveJointBand, joints, "0-based, the several-joint band's joints (else empty)"),
           FS_FIELD(ActiveJointBand, intervals, "rad, [(lo, hi), ...]"),
           FS_FIELD(ActiveJointBand, note, "why empty or a single angle (cyclic, no friction, a refusal)"));
  typed(band, {"active_joint", "intervals", "note"});

  auto ares = pyb::class_<AdjustmentResult>(m, "AdjustmentResult",
                                            "Both adjustment stages after a failure (radians): the passive joint brought "
                                            "to its target and braked, then the healthy joints to the final configuration.");
  readonly(ares, FS_FIELD(AdjustmentResult, status, "0 done, 3 infeasible (message says why)"),
           FS_FIELD(AdjustmentResult, message));
  ares.def_property_readonly("failed_joint", [](const AdjustmentResult& a) { return "J" + std::to_string(a.failed + 1); });
  readonly(ares, FS_FIELD(AdjustmentResult, active_joint),
           field("active_index", &AdjustmentResult::active, "0-based, the active joint (the first of several)"),
           FS_FIELD(AdjustmentResult, axis_relation));
  ares.def_property_readonly("pose_at_failure", [](const AdjustmentResult& a) { return a.pose_at_failure.matrix(); }, "(4, 4)");
  readonly(ares, FS_FIELD(AdjustmentResult, q_failure, "rad"),
           FS_FIELD(AdjustmentResult, dq_failure, "rad/s"),
           FS_FIELD(AdjustmentResult, target, "rad, the passive joint's target"),
           FS_FIELD(AdjustmentResult, passive, "the underactuated stage"),
           FS_FIELD(AdjustmentResult, q_post_brake, "rad, the passive joint braked and the active one at rest"),
           FS_FIELD(AdjustmentResult, lock_angle, "rad, where the brake caught the passive joint"),
           FS_FIELD(AdjustmentResult, passive_max_ee_excursion, "m"),
           FS_FIELD(AdjustmentResult, final_q, "rad, the healthy stage's target (re-solved at lock_angle)"),
           FS_FIELD(AdjustmentResult, final_q_source),
           FS_FIELD(AdjustmentResult, healthy, "the healthy-joint stage"),
           FS_FIELD(AdjustmentResult, healthy_done),
           FS_FIELD(AdjustmentResult, q_final, "rad, reached"),
           FS_FIELD(AdjustmentResult, ee_position_error, "m, |FK(q_final) - pose at failure|"),
           FS_FIELD(AdjustmentResult, ee_attitude_error, "rad"));
  ares.def_property_readonly("passive_excursion", [](const AdjustmentResult& a) { return arr(a.passive_excursion); },
                    "m, the end-effector's distance from its pose at failure at each passive.series sample");
  readonly(ares, FS_FIELD(AdjustmentResult, max_ee_excursion, "m, the bound the healthy-joint motion was held to (inf: none)"),
           FS_FIELD(AdjustmentResult, active_spec, "the active joint(s) as asked: auto, front, J3, ..."),
           FS_FIELD(AdjustmentResult, decision, "which controller and active joint decided, and why the earlier ones were passed over"),
           FS_FIELD(AdjustmentResult, brake_torque,
                    "N m the failed joint's brake holds (limits.brake_torque: the robot file's or the scenario's; "
                    "0: not given, not checked)"),
           FS_FIELD(AdjustmentResult, brake_torque_source, "file, scenario or '' (none)"),
           FS_FIELD(AdjustmentResult, peak_holding_torque,
                    "N m, the largest torque the brake must hold: the passive row of the whole arm's inverse "
                    "dynamics over the passive stage after the brake and the healthy-joint stage"),
           FS_FIELD(AdjustmentResult, peak_holding_time, "s, within peak_holding_stage"),
           FS_FIELD(AdjustmentResult, peak_holding_stage, "passive (after the brake) or healthy"),
           FS_FIELD(AdjustmentResult, holding_torque_ratio, "peak_holding_torque / brake_torque (NaN: no brake torque)"),
           FS_FIELD(AdjustmentResult, passive_holding_torque, "N m, the passive stage's part (recorded samples after the brake)"));
  ares.def_property_readonly("attempts", [](const AdjustmentResult& a) {
            pyb::list l;
            for (const auto& t : a.attempts) {
              pyb::dict d;
              d["controller"] = t.controller, d["active_joint"] = "J" + std::to_string(t.active + 1);
              d["reached"] = t.reached, d["passive_settle_time"] = t.passive_settle_time;
              d["closest"] = t.closest, d["message"] = t.message;
              l.append(d);
            }
            return l; }, "every (controller, active joint) tried, in order: dicts (radians, seconds)")
      .def_property_readonly("reachable_bands", [](const AdjustmentResult& a) {
            pyb::dict d;
            for (const auto& b : a.bands) d[pyb::str(band_label(b))] = b.intervals;
            return d; }, "per healthy joint as the active one: the lock angles [(lo, hi), ...] (rad) it can bring "
                         "the passive joint to rest at");
  readonly(ares, FS_FIELD(AdjustmentResult, bands, "ActiveJointBand per healthy joint (the study's reachable bands, with their notes)"));
  ares.def("tables", &adjustment_series,
           "The time series as tables (adjust_passive.csv, adjust_healthy.csv: columns in degrees "
           "and seconds, as the files hold them).")
      .def("series_csv", [](const AdjustmentResult& a) {
             std::vector<std::pair<std::string, std::string>> v;
             for (const auto& f : adjustment_series_csv(a)) v.emplace_back(f.name, f.text);
             return v;
           }, "The CSV files' (name, text), as `freeswing treat` and `freeswing adjust` write them.");
  readonly_view(ares, "passive_options", &AdjustmentResult::passive_options, "as used (friction resolved; read-only)");
  readonly_view(ares, "limits", &AdjustmentResult::limits, "the motions' limits (read-only)");
  typed(ares, {"status", "failed_joint", "active_joint", "target", "lock_angle", "ee_position_error"});
  with_json<AdjustmentResult>(ares);

  pyb::class_<ReducedModel>(m, "ReducedModel",
                            "The 2-DOF active/passive model of an arm with a free-swinging joint "
                            "(docs/method.md §4). Angles are absolute joint angles (rad); rows/columns are "
                            "ordered (active, passive).")
      .def_property_readonly("active_joint", [](const ReducedModel& r) { return "J" + std::to_string(r.active_joint() + 1); })
      .def_property_readonly("passive_joint", [](const ReducedModel& r) { return "J" + std::to_string(r.passive_joint() + 1); })
      .def_property_readonly("active_index", &ReducedModel::active_joint, "0-based")
      .def_property_readonly("passive_index", &ReducedModel::passive_joint, "0-based")
      .def_property_readonly("active_is_proximal", &ReducedModel::active_is_proximal)
      .def_property_readonly("axis_relation", [](const ReducedModel& r) { return std::string(to_string(r.axis_relation())); },
                             "'perpendicular', 'parallel' or 'general'")
      .def_property_readonly("axis_angle", &ReducedModel::axis_angle, "rad, between the joint axes (0..pi/2)")
      .def_property_readonly("active_links", [](const ReducedModel& r) { return link_names(r.active_links()); })
      .def_property_readonly("passive_links", [](const ReducedModel& r) { return link_names(r.passive_links()); })
      .def_property_readonly("active_mass", [](const ReducedModel& r) { return r.active_body().mass; })
      .def_property_readonly("passive_mass", [](const ReducedModel& r) { return r.passive_body().mass; })
      .def_property_readonly("active_com", [](const ReducedModel& r) { return Eigen::Vector3d(r.active_body_world().com); },
                             "fused COM of the active link, base frame, at q (m)")
      .def_property_readonly("passive_com", [](const ReducedModel& r) { return Eigen::Vector3d(r.passive_body_world().com); })
      .def_property_readonly("active_inertia", [](const ReducedModel& r) { return Eigen::Matrix3d(r.active_body_world().inertia); },
                             "fused inertia about its COM, base axes, at q (kg m^2)")
      .def_property_readonly("passive_inertia", [](const ReducedModel& r) { return Eigen::Matrix3d(r.passive_body_world().inertia); })
      .def_property_readonly("active_body", [](const ReducedModel& r) { return r.active_body(); },
                             "mass/com/inertia in the frame after the active joint's rotation")
      .def_property_readonly("passive_body", [](const ReducedModel& r) { return r.passive_body(); })
      .def_property_readonly("q", [](const ReducedModel& r) { return r.q0(); })
      .def_property_readonly("qa0", &ReducedModel::qa0)
      .def_property_readonly("qp0", &ReducedModel::qp0)
      .def_property_readonly("dqa0", &ReducedModel::dqa0,
                             "active joint's velocity just after the other joints are braked (rad/s)")
      .def_property_readonly("dqp0", &ReducedModel::dqp0, "the same for the passive joint (rad/s)")
      .def_property_readonly("dq", [](const ReducedModel& r) { return r.dq_at_failure(); },
                             "the full arm's joint velocities at failure (rad/s)")
      .def_property_readonly("active_limits", [](const ReducedModel& r) {
        return std::make_pair(r.active_lower(), r.active_upper()); }, "(lower, upper) rad")
      .def_property_readonly("gravity", [](const ReducedModel& r) { return Eigen::Vector3d(r.gravity()); })
      .def("mass_matrix", [](const ReducedModel& r, double qa, double qp) { check_finite({qa, qp}, "qa/qp"); return Eigen::Matrix2d(r.mass_matrix(qa, qp)); },
           pyb::arg("qa"), pyb::arg("qp"), "2x2 inertia matrix (closed form).")
      .def("bias", [](const ReducedModel& r, double qa, double qp, double dqa, double dqp) {
             check_finite({qa, qp, dqa, dqp}, "qa/qp/dqa/dqp");
             return Eigen::Vector2d(r.bias(qa, qp, dqa, dqp)); },
           pyb::arg("qa"), pyb::arg("qp"), pyb::arg("dqa"), pyb::arg("dqp"), "Coriolis/centrifugal torques (closed form).")
      .def("gravity_torque", [](const ReducedModel& r, double qa, double qp) { check_finite({qa, qp}, "qa/qp"); return Eigen::Vector2d(r.gravity_torque(qa, qp)); },
           pyb::arg("qa"), pyb::arg("qp"))
      .def("mass_matrix_kdl", [](const ReducedModel& r, double qa, double qp) { return Eigen::Matrix2d(r.mass_matrix_kdl(qa, qp)); },
           pyb::arg("qa"), pyb::arg("qp"), "The same from KDL::ChainDynParam on the 2-DOF chain.")
      .def("bias_kdl", [](const ReducedModel& r, double qa, double qp, double dqa, double dqp) { return Eigen::Vector2d(r.bias_kdl(qa, qp, dqa, dqp)); },
           pyb::arg("qa"), pyb::arg("qp"), pyb::arg("dqa"), pyb::arg("dqp"))
      .def("gravity_torque_kdl", [](const ReducedModel& r, double qa, double qp) { return Eigen::Vector2d(r.gravity_torque_kdl(qa, qp)); },
           pyb::arg("qa"), pyb::arg("qp"))
      .def("kinetic_energy", &ReducedModel::kinetic_energy, pyb::arg("qa"), pyb::arg("qp"), pyb::arg("dqa"), pyb::arg("dqp"))
      .def("__repr__", [](const ReducedModel& r) {
        return "<freeswing.ReducedModel active J" + std::to_string(r.active_joint() + 1) + ", passive J" +
               std::to_string(r.passive_joint() + 1) + ", " + to_string(r.axis_relation()) + ">";
      });

  m.def(
      "reconfigure",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& q, const std::string& active,
         const pyb::object& gravity, const pyb::object& dq) {
        const int k = one_joint(r, failed_joint, "failed_joint");
        Eigen::VectorXd v;
        if (!dq.is_none()) {
          Batch b = as_batch(dq, r.n(), "dq");
          require(b.single, "dq: expected one velocity vector of shape (" + std::to_string(r.n()) + ",)");
          v = Eigen::Map<const Eigen::VectorXd>(b.data(), r.n());
        }
        const ActiveSpec a = parse_active_spec(active);
        return ReducedModel(r, k, config(r, q, "q"), active_candidates(r.n(), k, a).front(), gravity_vec(gravity), v);
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("q"), pyb::arg("active") = "front",
      pyb::arg("gravity") = pyb::none(), pyb::arg("dq") = pyb::none(),
      "Dynamics model reconfiguration: the 2-DOF active/passive model of robot at q with "
      "failed_joint free-swinging. active='front' (J(k-1); J2 when J1 fails; also 'auto'), 'back' (J(k+1)) "
      "or any healthy joint 'J3' (the bodies between the two joints locked into one link). "
      "gravity: None (orbit) or a 3-vector in the base frame. dq: joint velocities at failure "
      "(rad/s, all joints; None = at rest): the other joints are braked at once and the two free "
      "joints keep their generalized momenta.");

  m.def("passive_is_cyclic", &passive_is_cyclic, pyb::arg("model"),
        "True when nothing depends on the passive angle (its rest angle is then fixed).");
  m.def("natural_rest_angle", &natural_rest_angle, pyb::arg("model"), pyb::arg("friction"),
        "qp0 + p_p(0)/friction: where a cyclic passive joint comes to rest (rad).");
  m.def(
      "reachable_band",
      [](const ReducedModel& model, const pyb::object& options, int samples, const pyb::kwargs& kw) {
        const PassiveOptions o = options_from<PassiveOptions>(options, kw, "reachable_band");
        pyb::gil_scoped_release nogil;
        return reachable_band(model, o, samples);
      },
      pyb::arg("model"), pyb::arg("options") = pyb::none(), pyb::arg("samples") = 49,
      "The lock angles [(lo, hi), ...] (rad) the model's active joint can bring its passive joint to "
      "rest at over pd-shooting's set-points within the active joint's limits (dynamics/reachable_band.hpp).");
  auto cspec = pyb::class_<ControllerSpec>(m, "ControllerSpec", "What a registered passive-joint controller does and reads.");
  readonly(cspec, FS_FIELD(ControllerSpec, name),
           FS_FIELD(ControllerSpec, description),
           FS_FIELD(ControllerSpec, needs_friction, "refuses a passive joint without friction (it would never come to rest)"),
           FS_FIELD(ControllerSpec, options, "the PassiveOptions fields it reads besides the common ones"),
           FS_FIELD(ControllerSpec, several_joints, "drives several joints at once on the whole arm (ocp), not a 2-DOF model"));
  typed(cspec, {"name", "needs_friction", "options"});
  m.def("controller_specs", [] {
    std::vector<ControllerSpec> v;
    for (const auto& c : controller_registry()) v.push_back(c.spec);
    return v;
  }, "The registered controllers' specs, in registry order.");
  m.def("controller_spec", [](const std::string& name) { return find_controller(name).spec; }, pyb::arg("name"),
        "The spec of one controller (InputError naming the known ones if it is not registered).");
  m.def("controllers", []() {
    std::vector<std::pair<std::string, std::string>> v;
    for (const auto& c : controller_registry()) v.emplace_back(c.spec.name, c.spec.description);
    return v;
  }, "Registered passive-joint controllers: [(name, description)].");

  m.def(
      "adjust_passive",
      [](const ReducedModel& model, double target, const pyb::object& options, const pyb::kwargs& kw) {
        const PassiveOptions o = options_from<PassiveOptions>(options, kw, "adjust_passive");
        pyb::gil_scoped_release nogil;
        return adjust_passive(model, target, o);
      },
      pyb::arg("model"), pyb::arg("target"), pyb::arg("options") = pyb::none(),
      "Underactuated stage: drive the active joint so that the passive joint comes to rest at "
      "target (rad) and is braked, starting from the model's state at failure (qa0, qp0, dqa0, "
      "dqp0). options: a PassiveOptions (default PassiveOptions()); keywords override its fields "
      "(controller, omega_n, zeta, friction, dt, t_max, ...). Returns a PassiveResult.");

  m.def(
      "adjust_healthy",
      [](const Robot& r, const pyb::object& locked_joint, double lock_angle, const pyb::object& q_start,
         const pyb::object& final_q, const pyb::object& options, const pyb::object& limits, const pyb::kwargs& kw) {
        const int k = one_joint(r, locked_joint, "locked_joint");
        require(std::isfinite(lock_angle), "lock_angle: must be finite");
        HealthyOptions o = options_from<HealthyOptions>(options, kw, "adjust_healthy");
        if (!limits.is_none()) o.limits = limits_arg(r, limits);
        require(std::isfinite(o.dt) && o.dt > 0 && o.dt <= 0.1, "dt: must be in (0, 0.1] s");
        const Eigen::VectorXd qs = config(r, q_start, "q_start"), qf = config(r, final_q, "final_q");
        pyb::gil_scoped_release nogil;
        return adjust_healthy(r, k, lock_angle, qs, qf, o);
      },
      pyb::arg("robot"), pyb::arg("locked_joint"), pyb::arg("lock_angle"), pyb::arg("q_start"),
      pyb::arg("final_q"), pyb::arg("options") = pyb::none(), pyb::arg("limits") = pyb::none(),
      "Healthy-joint stage: locked_joint braked at lock_angle, the other joints moved from q_start "
      "(at rest) to final_q along one synchronised rest-to-rest joint motion within every joint's "
      "speed, acceleration and torque limits (limits: the scenario-style overrides "
      "{max_velocity_deg_s, max_acceleration_deg_s2}, None = the robot file's and the defaults), "
      "tracked by computed torque. options: a HealthyOptions; keywords override its fields "
      "(omega_n, zeta, dt, tol_q, tol_v, t_max, record_dt, gravity, limit_margin). Returns a "
      "HealthyResult.");

  m.def(
      "adjust",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& q, double target,
         const pyb::object& options, const pyb::object& dq, const pyb::object& final_q) {
        const int k = one_joint(r, failed_joint, "failed_joint");
        const Eigen::VectorXd qv = config(r, q, "q");
        Eigen::VectorXd dqv = Eigen::VectorXd::Zero(r.n());
        if (!dq.is_none()) dqv = config(r, dq, "dq");
        require(std::isfinite(target), "target: must be finite");
        require(options.is_none() || pyb::isinstance<AdjustmentOptions>(unwrap_view(options)),
                "options: expected an AdjustmentOptions, got " +
                    pyb::type::of(options).attr("__name__").cast<std::string>());
        const AdjustmentOptions o = options_from<AdjustmentOptions>(options, pyb::dict(), "adjust");
        Eigen::VectorXd fq;
        if (!final_q.is_none()) fq = config(r, final_q, "final_q");
        AdjustmentResult a;
        {
          pyb::gil_scoped_release nogil;
          a = adjust(r, k, qv, dqv, target, fq.size() ? &fq : nullptr, o);
        }
        return a;
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("q"), pyb::arg("target"),
      pyb::arg("options") = pyb::none(), pyb::kw_only(), pyb::arg("dq") = pyb::none(),
      pyb::arg("final_q") = pyb::none(),
      "Both adjustment stages, the C++ implementation `treat` uses, with an AdjustmentOptions "
      "(None: its defaults). Returns an AdjustmentResult (radians; its to_json() is summary.json's "
      "'adjustment' object, its tables() the CSV files').");

  m.def(
      "coriolis_kdl",
      [](const Robot& r, const pyb::object& q, const pyb::object& dq) {
        const Eigen::VectorXd a = config(r, q, "q"), b = config(r, dq, "dq");
        KDL::ChainDynParam dyn(r.chain(), KDL::Vector::Zero());
        KDL::JntArray qa(r.n()), qd(r.n()), c(r.n());
        qa.data = a;
        qd.data = b;
        dyn.JntToCoriolis(qa, qd, c);
        return Eigen::VectorXd(c.data);
      },
      pyb::arg("robot"), pyb::arg("q"), pyb::arg("dq"),
      "Full-arm Coriolis/centrifugal torques C(q, dq) dq from KDL::ChainDynParam (reference).");
}
