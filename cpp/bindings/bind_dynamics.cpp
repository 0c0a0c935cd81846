// freeswing._core: ReducedModel (reconfigure), the underactuated passive-joint stage, the
// healthy-joint stage and the controller registry.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <kdl/chaindynparam.hpp>

#include "arrays.hpp"
#include "freeswing/dynamics/healthy_stage.hpp"
#include "freeswing/core/indices.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/dynamics/underactuated.hpp"
#include "freeswing/pipeline/adjustment.hpp"
#include "freeswing/pipeline/treatment_report.hpp"
#include "bindings.hpp"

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

}  // namespace

namespace freeswing::py {

Eigen::Vector3d gravity_vec(const pyb::handle& g) {
  if (g.is_none()) return Eigen::Vector3d::Zero();
  DArray a = as_darray(g, "gravity");
  require(a.ndim() == 1 && a.shape(0) == 3, "gravity: expected a 3-vector in the base frame (m/s^2)");
  Eigen::Vector3d v(a.data()[0], a.data()[1], a.data()[2]);
  require(v.allFinite(), "gravity: must be finite");
  return v;
}

}  // namespace freeswing::py

namespace {

pyb::dict body_dict(const BodyInertia& b) {
  pyb::dict d;
  d["mass"] = b.mass;
  d["com"] = b.com;
  d["inertia"] = b.inertia;
  return d;
}

std::vector<std::string> link_names(const std::vector<int>& v) {
  std::vector<std::string> s;
  for (int i : v) s.push_back("L" + std::to_string(i + 1));
  return s;
}

void check_finite(std::initializer_list<double> v, const char* what) {
  for (double x : v) require(std::isfinite(x), std::string(what) + ": must be finite");
}

template <class T>
pyb::array_t<double> arr(const std::vector<T>& v) {
  return pyb::array_t<double>(v.size(), v.data());
}

}  // namespace

namespace freeswing::py {

// {"max_velocity_deg_s": x | [n], "max_acceleration_deg_s2": x | [n]} → overrides (rad).
LimitOverrides limit_overrides(const pyb::object& obj, int n) {
  LimitOverrides o;
  if (obj.is_none()) return o;
  require(pyb::isinstance<pyb::dict>(obj), "limits: expected a dict with max_velocity_deg_s and/or max_acceleration_deg_s2");
  const pyb::dict d = obj.cast<pyb::dict>();
  for (auto item : d) {
    const std::string k = item.first.cast<std::string>();
    std::vector<double>* out = k == "max_velocity_deg_s" ? &o.max_velocity
                               : k == "max_acceleration_deg_s2" ? &o.max_acceleration : nullptr;
    require(out != nullptr, "limits: unknown key '" + k + "' (max_velocity_deg_s, max_acceleration_deg_s2)");
    DArray a = as_darray(item.second, "limits." + k);
    require(a.ndim() <= 1 && (a.size() == 1 || a.size() == n),
            "limits." + k + ": expected one value or " + std::to_string(n));
    for (pyb::ssize_t i = 0; i < a.size(); ++i) {
      require(std::isfinite(a.data()[i]) && a.data()[i] > 0, "limits." + k + ": must be > 0");
      out->push_back(a.data()[i] * M_PI / 180);
    }
  }
  return o;
}

}  // namespace freeswing::py

namespace {

pyb::dict series_dict(const Series& S) {
  pyb::dict s;
  s["t"] = arr(S.t);
  s["qa"] = arr(S.qa);
  s["qp"] = arr(S.qp);
  s["dqa"] = arr(S.dqa);
  s["dqp"] = arr(S.dqp);
  s["tau"] = arr(S.tau);
  return s;
}

pyb::dict healthy_series(const Robot& r, const HealthyResult& h) {
  pyb::dict d;
  d["t"] = arr(h.t);
  DArray Q = new_array({static_cast<pyb::ssize_t>(h.t.size()), r.n()});
  std::copy(h.Q.begin(), h.Q.end(), Q.mutable_data());
  d["Q"] = Q;
  d["excursion"] = arr(h.excursion);
  return d;
}

}  // namespace

void bind_dynamics(pybind11::module_& m) {
  pyb::class_<ReducedModel>(m, "ReducedModel",
                            "The 2-DOF active/passive model of an arm with a free-swinging joint "
                            "(SPEC §4). Angles are absolute joint angles (rad); rows/columns are "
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
      .def_property_readonly("active_body", [](const ReducedModel& r) { return body_dict(r.active_body()); },
                             "mass/com/inertia in the frame after the active joint's rotation")
      .def_property_readonly("passive_body", [](const ReducedModel& r) { return body_dict(r.passive_body()); })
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
        return ReducedModel(r, k, config(r, q, "q"), parse_active_side(active), gravity_vec(gravity), v);
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("q"), pyb::arg("active") = "front",
      pyb::arg("gravity") = pyb::none(), pyb::arg("dq") = pyb::none(),
      "Dynamics model reconfiguration: the 2-DOF active/passive model of robot at q with "
      "failed_joint free-swinging. active='front' (J(k-1); J2 when J1 fails) or 'back' (J(k+1)). "
      "gravity: None (orbit) or a 3-vector in the base frame. dq: joint velocities at failure "
      "(rad/s, all joints; None = at rest): the other joints are braked at once and the two free "
      "joints keep their generalized momenta.");

  m.def("passive_is_cyclic", &passive_is_cyclic, pyb::arg("model"),
        "True when nothing depends on the passive angle (its rest angle is then fixed).");
  m.def("natural_rest_angle", &natural_rest_angle, pyb::arg("model"), pyb::arg("friction"),
        "qp0 + p_p(0)/friction: where a cyclic passive joint comes to rest (rad).");
  m.def("controllers", []() {
    std::vector<std::pair<std::string, std::string>> v;
    for (const auto& c : controllers()) v.emplace_back(c.name, c.description);
    return v;
  }, "Registered passive-joint controllers: [(name, description)].");

  m.def(
      "adjust_passive",
      [](const ReducedModel& model, double target, const std::string& controller, double omega_n,
         double zeta, const pyb::object& friction, double friction_tau, double dt, double tol_q,
         double tol_v, double t_max, double record_dt, double pfl_duration, double min_coupling,
         bool enforce_active_limits, double active_max_velocity, double active_max_acceleration,
         double active_max_torque, bool passive_stops) {
        PassiveOptions o;
        o.controller = controller;
        o.gains = {omega_n, zeta};
        if (!friction.is_none()) {
          o.friction = friction.cast<double>();
          require(std::isfinite(o.friction) && o.friction >= 0, "friction: must be finite and >= 0 N m s/rad");
        }
        o.friction_tau = friction_tau;
        o.dt = dt;
        o.tol_q = tol_q;
        o.tol_v = tol_v;
        o.t_max = t_max;
        o.record_dt = record_dt;
        o.pfl_duration = pfl_duration;
        o.min_coupling = min_coupling;
        o.enforce_active_limits = enforce_active_limits;
        o.active_max_velocity = active_max_velocity;
        o.active_max_acceleration = active_max_acceleration;
        o.active_max_torque = active_max_torque;
        o.passive_stops = passive_stops;
        PassiveResult r;
        {
          pyb::gil_scoped_release nogil;
          r = adjust_passive(model, target, o);
        }
        pyb::dict d;
        d["controller"] = r.controller;
        d["friction"] = r.friction;
        d["settled"] = r.settled;
        d["passive_settle_time"] = r.passive_settle_time;
        d["active_settle_time"] = r.active_settle_time;
        d["passive_final"] = r.passive_final;
        d["active_final"] = r.active_final;
        d["passive_error"] = r.passive_error;
        d["peak_torque"] = r.peak_torque;
        d["qa_star"] = r.qa_star;
        d["min_coupling"] = r.min_coupling;
        d["t_end"] = r.t_end;
        d["shots"] = r.shots;
        d["active_max_velocity"] = r.limits.velocity;
        d["active_max_acceleration"] = r.limits.acceleration;
        d["active_max_torque"] = r.limits.torque;
        d["peak_active_speed"] = r.peak_active_speed;
        d["peak_active_acceleration"] = r.peak_active_acceleration;
        d["peak_passive_speed"] = r.peak_passive_speed;
        d["reference_duration"] = r.reference_duration;
        d["slowdowns"] = r.slowdowns;
        d["stop_hits"] = r.stop_hits;
        d["first_stop_time"] = r.first_stop_time;
        d["stop_angle"] = r.stop_angle;
        d["series"] = series_dict(r.series);
        return d;
      },
      pyb::arg("model"), pyb::arg("target"), pyb::arg("controller") = "pd-shooting",
      pyb::arg("omega_n") = PdGains{}.omega_n, pyb::arg("zeta") = PdGains{}.zeta,
      pyb::arg("friction") = pyb::none(), pyb::arg("friction_tau") = PassiveOptions{}.friction_tau,
      pyb::arg("dt") = PassiveOptions{}.dt, pyb::arg("tol_q") = PassiveOptions{}.tol_q,
      pyb::arg("tol_v") = PassiveOptions{}.tol_v, pyb::arg("t_max") = PassiveOptions{}.t_max,
      pyb::arg("record_dt") = PassiveOptions{}.record_dt,
      pyb::arg("pfl_duration") = PassiveOptions{}.pfl_duration,
      pyb::arg("min_coupling") = PassiveOptions{}.min_coupling,
      pyb::arg("enforce_active_limits") = PassiveOptions{}.enforce_active_limits,
      pyb::arg("active_max_velocity") = NAN, pyb::arg("active_max_acceleration") = NAN,
      pyb::arg("active_max_torque") = NAN, pyb::arg("passive_stops") = true,
      "Underactuated stage: drive the active joint so that the passive joint comes to rest at "
      "target (rad) and is braked, starting from the model's state at failure (qa0, qp0, dqa0, "
      "dqp0). friction None: M_pp / friction_tau. The active joint keeps its speed, acceleration "
      "and torque limits (rad/s, rad/s^2, N m; NaN = the robot file's or the default; torque 0 = "
      "none); the passive joint's position limits are inelastic stops unless passive_stops=False.");

  m.def(
      "adjust_healthy",
      [](const Robot& r, const pyb::object& locked_joint, double lock_angle, const pyb::object& q_start,
         const pyb::object& final_q, double omega_n, double zeta, double dt, double tol_q, double tol_v,
         double t_max, double record_dt, const pyb::object& gravity, const pyb::object& limits) {
        const int k = one_joint(r, locked_joint, "locked_joint");
        require(std::isfinite(lock_angle), "lock_angle: must be finite");
        HealthyOptions o;
        o.gains = {omega_n, zeta};
        o.dt = dt;
        o.tol_q = tol_q;
        o.tol_v = tol_v;
        o.t_max = t_max;
        o.record_dt = record_dt;
        o.gravity = gravity_vec(gravity);
        o.limits = motion_limits(r, limit_overrides(limits, r.n()));
        require(std::isfinite(dt) && dt > 0 && dt <= 0.1, "dt: must be in (0, 0.1] s");
        const Eigen::VectorXd qs = config(r, q_start, "q_start"), qf = config(r, final_q, "final_q");
        HealthyResult h;
        {
          pyb::gil_scoped_release nogil;
          h = adjust_healthy(r, k, lock_angle, qs, qf, o);
        }
        pyb::dict d;
        d["settled"] = h.settled;
        d["settle_time"] = h.settle_time;
        d["final_error"] = h.final_error;
        d["q_reached"] = h.q_reached;
        d["peak_torque"] = h.peak_torque;
        d["free_joints"] = h.free_joints;
        d["motion"] = h.motion;
        d["duration"] = h.duration;
        d["slowdowns"] = h.slowdowns;
        d["peak_velocity_ratio"] = h.peak_velocity_ratio;
        d["peak_acceleration_ratio"] = h.peak_acceleration_ratio;
        d["peak_torque_ratio"] = h.peak_torque_ratio;
        d["max_ee_excursion"] = h.max_ee_excursion;
        pyb::dict srs = healthy_series(r, h);
        for (auto kv : srs) d[kv.first] = kv.second;
        return d;
      },
      pyb::arg("robot"), pyb::arg("locked_joint"), pyb::arg("lock_angle"), pyb::arg("q_start"),
      pyb::arg("final_q"), pyb::arg("omega_n") = PdGains{}.omega_n, pyb::arg("zeta") = PdGains{}.zeta,
      pyb::arg("dt") = HealthyOptions{}.dt, pyb::arg("tol_q") = HealthyOptions{}.tol_q,
      pyb::arg("tol_v") = HealthyOptions{}.tol_v, pyb::arg("t_max") = HealthyOptions{}.t_max,
      pyb::arg("record_dt") = HealthyOptions{}.record_dt, pyb::arg("gravity") = pyb::none(),
      pyb::arg("limits") = pyb::none(),
      "Healthy-joint stage: locked_joint braked at lock_angle, the other joints moved from q_start "
      "(at rest) to final_q along one synchronised rest-to-rest joint motion within every joint's "
      "speed, acceleration and torque limits (limits: the scenario-style overrides, None = the "
      "robot file's and the defaults), tracked by computed torque.");

  m.def(
      "adjust",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& q, double target,
         const std::string& controller, double omega_n, double zeta, const pyb::object& friction,
         double friction_tau, const pyb::object& final_q, const std::string& active, const pyb::object& gravity,
         double dt, const pyb::object& dq, double pfl_duration, double min_coupling, bool enforce_active_limits,
         const pyb::object& limits, double max_ee_excursion, double t_max) {
        const int k = one_joint(r, failed_joint, "failed_joint");
        const Eigen::VectorXd qv = config(r, q, "q");
        Eigen::VectorXd dqv = Eigen::VectorXd::Zero(r.n());
        if (!dq.is_none()) dqv = config(r, dq, "dq");
        require(std::isfinite(target), "target: must be finite");
        AdjustmentOptions o;
        o.side = parse_active_side(active);
        o.gravity = gravity_vec(gravity);
        o.limits = limit_overrides(limits, r.n());
        require(!(max_ee_excursion <= 0), "max_ee_excursion_m: must be > 0 m");
        o.max_ee_excursion = std::isnan(max_ee_excursion) ? INFINITY : max_ee_excursion;
        PassiveOptions& p = o.passive;
        p.controller = controller;
        p.gains = {omega_n, zeta};
        if (!friction.is_none()) {
          p.friction = friction.cast<double>();
          require(std::isfinite(p.friction) && p.friction >= 0, "friction: must be finite and >= 0 N m s/rad");
        }
        p.friction_tau = friction_tau;
        p.dt = dt;
        p.t_max = t_max;
        p.pfl_duration = pfl_duration;
        p.min_coupling = min_coupling;
        p.enforce_active_limits = enforce_active_limits;
        Eigen::VectorXd fq;
        if (!final_q.is_none()) fq = config(r, final_q, "final_q");
        AdjustmentResult a;
        {
          pyb::gil_scoped_release nogil;
          a = adjust(r, k, qv, dqv, target, fq.size() ? &fq : nullptr, o);
        }
        pyb::dict d;
        d["summary_json"] = adjustment_json(r, a, o.max_ee_excursion);
        pyb::dict csv;
        for (const auto& f : adjustment_series_csv(r, a)) csv[pyb::str(f.name)] = f.text;
        d["csv"] = csv;
        d["stage1"] = series_dict(a.passive.series);
        d["stage2"] = healthy_series(r, a.healthy);
        return d;
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("q"), pyb::arg("target"),
      pyb::arg("controller") = "pd-shooting", pyb::arg("omega_n") = PdGains{}.omega_n,
      pyb::arg("zeta") = PdGains{}.zeta, pyb::arg("friction") = pyb::none(),
      pyb::arg("friction_tau") = PassiveOptions{}.friction_tau, pyb::arg("final_q") = pyb::none(),
      pyb::arg("active") = "front", pyb::arg("gravity") = pyb::none(), pyb::arg("dt") = PassiveOptions{}.dt,
      pyb::arg("dq") = pyb::none(), pyb::arg("pfl_duration") = PassiveOptions{}.pfl_duration,
      pyb::arg("min_coupling") = PassiveOptions{}.min_coupling,
      pyb::arg("enforce_active_limits") = PassiveOptions{}.enforce_active_limits,
      pyb::arg("limits") = pyb::none(), pyb::arg("max_ee_excursion") = NAN,
      pyb::arg("t_max") = PassiveOptions{}.t_max,
      "Both adjustment stages, the C++ implementation `treat` uses: returns the summary JSON text "
      "(summary.json's 'adjustment' object), the CSV texts (adjust_passive.csv, adjust_healthy.csv) "
      "and the series (stage1: t, qa, qp, dqa, dqp, tau; stage2: t, Q, excursion).");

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
