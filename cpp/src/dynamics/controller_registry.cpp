// The registry of passive-joint controllers by name: one entry per controller, with its spec.
#include "dynamics/passive_loop.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

std::unique_ptr<PassiveController> make_pd_shooting_controller();  // controller_pd_shooting.cpp
std::unique_ptr<PassiveController> make_pfl_controller();          // controller_pfl.cpp
std::unique_ptr<PassiveController> make_cruise_controller();       // controller_cruise.cpp
#ifdef FREESWING_HAVE_CASADI
std::unique_ptr<PassiveController> make_ocp_controller();          // controller_ocp.cpp
#endif

PassiveResult PassiveController::run_several(const SeveralJointsProblem&) const {
  throw InputError("this controller drives one active joint (several joints at once: controller ocp)");
}

PassiveResult SeveralJointsController::run(const ReducedModel&, double, const PassiveOptions&) const {
  passive::refuse(name_ + ": drives several joints on the whole arm (active: [J3, J5] | all)");
}

PassiveResult SeveralJointsController::run_several(const SeveralJointsProblem& p) const {
  try {
    return solve_(p);
  } catch (const passive::Refusal& e) {
    PassiveResult r;
    r.controller = name_;
    r.refusal = e.why;
    return r;
  }
}

namespace {
Registry<ControllerInfo>& registry() {
  // {name, description, needs_friction, options}; other ControllerSpec fields set by name below
  static Registry<ControllerInfo> table{[] {
    std::vector<ControllerInfo> v = {
      {{"pd-shooting",
        "the paper's PD (computed torque, Kp = wn^2, Kd = 2 zeta wn) on the active joint around a "
        "minimum-time reference within its limits; its set-point is found by a root search on the "
        "passive joint's simulated settling angle",
        true,
        {"omega_n", "zeta", "enforce_active_limits"}},
       make_pd_shooting_controller},
      {{"pfl",
        "Spong's non-collocated partial feedback linearization: the passive joint tracks a quintic "
        "reference through the inertial coupling; refuses where |M_pa| is too weak, and lengthens the "
        "reference until the active joint keeps its limits",
        false,
        {"omega_n", "zeta", "pfl_duration", "min_coupling", "enforce_active_limits"}},
       make_pfl_controller},
      {{"cruise",
        "several active joints braked in motion together: each ramps at its acceleration limit to a common "
        "fraction c of its speed limit in the sign of its coupling M_pj at failure, the passive joint is "
        "braked the moment it is at rest, then each active joint stops within its limits; c is found by a "
        "root search on the simulated rest angle (whole-arm dynamics, no solver)",
        true,
        {}},
       make_cruise_controller},
    };
#ifdef FREESWING_HAVE_CASADI
    {
      ControllerInfo ocp{{"ocp",
                          "several active joints at once by optimal control on the whole arm: direct multiple "
                          "shooting of the full n-joint dynamics (CasADi AD, IPOPT), free duration T, objective "
                          "T + effort_weight * integral of sum (qdd_j / a_max_j)^2; the passive joint unactuated "
                          "(its friction only), every active joint's limits as constraints",
                          true,
                          {"omega_n", "zeta"}},
                         make_ocp_controller};
      ocp.spec.several_joints = true;
      ocp.spec.params = {
          {"intervals", 12, 4, 400, "shooting intervals N over the duration T"},
          {"substeps", 2, 1, 20, "RK4 steps per shooting interval"},
          {"effort_weight", 0.05, 0, 1e4, "w of T + w * integral of sum (qdd_j / a_max_j)^2 dt (s per unit)"},
          {"max_iter", 150, 1, 1e5, "IPOPT iterations per solve"},
          {"max_cpu_s", 0, 0, 1e5, "s of CPU per IPOPT solve (each initial guess, each correction); "
                                   "0: no cap (a cap makes the result depend on the machine)"},
          {"guess_duration", 0, 0, 1e5, "s, T of the initial guess without a warm start (0: from the limits)"},
          {"exact_hessian", 0, 0, 1, "1: IPOPT with the exact Hessian (CasADi AD); 0: limited-memory BFGS of the AD gradients"},
      };
      v.push_back(std::move(ocp));
    }
#endif
    for (auto& c : v) {
      if (c.spec.name == "pd-shooting") c.spec.settling_scan = true;
      if (c.spec.name == "cruise") c.spec.several_joints = true;
    }
    return v;
  }()};
  return table;
}
}  // namespace

const std::vector<ControllerInfo>& controller_registry() { return registry().entries(); }

void register_controller(ControllerInfo info) { registry().add(named_with_factory(std::move(info), "controller")); }

std::map<std::string, double> controller_params(const ControllerSpec& spec, const std::map<std::string, double>& given,
                                                const std::string& field) {
  std::map<std::string, double> out;
  for (const auto& p : spec.params) out[p.name] = p.default_value;
  for (const auto& [name, v] : given) {
    const ControllerParam* p = nullptr;
    for (const auto& q : spec.params)
      if (q.name == name) p = &q;
    if (!p) {
      std::vector<std::string> names;
      for (const auto& q : spec.params) names.push_back(q.name);
      const std::string known = join_names(names);
      throw InputError(field + "." + name + ": controller '" + spec.name + "' has no parameter '" + name + "' (" +
                       (known.empty() ? "it has none" : "it has: " + known) + ")");
    }
    if (!(v >= p->lo && v <= p->hi))
      throw InputError(field + "." + name + ": must be in [" + std::to_string(p->lo) + ", " + std::to_string(p->hi) +
                       "] (" + p->description + ")");
    out[name] = v;
  }
  return out;
}

std::vector<std::string> controller_names() { return registry().names(); }

const ControllerInfo& find_controller(const std::string& name) {
  return registry().get<InputError>(
      name, [&](const std::string& known) { return "controller: unknown '" + name + "' (choose one of: " + known + ")"; });
}

}  // namespace freeswing
