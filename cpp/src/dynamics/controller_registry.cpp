// The registry of passive-joint controllers by name: one entry per controller, with its spec.
#include "freeswing/core/error.hpp"
#include "freeswing/dynamics/controller.hpp"

namespace freeswing {

std::unique_ptr<PassiveController> make_pd_shooting_controller();  // controller_pd_shooting.cpp
std::unique_ptr<PassiveController> make_pfl_controller();          // controller_pfl.cpp

const std::vector<ControllerInfo>& controller_registry() {
  // {name, description, needs_friction, options}
  static const std::vector<ControllerInfo> table = {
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
  };
  return table;
}

std::vector<std::string> controller_names() {
  std::vector<std::string> n;
  for (const auto& c : controller_registry()) n.push_back(c.spec.name);
  return n;
}

const ControllerInfo& find_controller(const std::string& name) {
  std::string names;
  for (const auto& c : controller_registry()) {
    if (name == c.spec.name) return c;
    names += (names.empty() ? "" : ", ") + c.spec.name;
  }
  throw InputError("controller: unknown '" + name + "' (choose one of: " + names + ")");
}

}  // namespace freeswing
