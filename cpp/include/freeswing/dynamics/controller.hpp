#pragma once
// The passive-joint controllers of the underactuated stage (docs/method.md §5), in the planners'
// registry shape: every controller behind one interface, found by name in a registry that also
// says what each one needs (ControllerSpec). A new controller is one file in cpp/src/dynamics/
// (a PassiveController subclass and a factory function) plus one entry in
// controller_registry.cpp.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing {

class PassiveController {
 public:
  virtual ~PassiveController() = default;
  // Options are validated by adjust_passive(). Drives the active joint of m until the passive
  // joint is braked at target and the active joint is at rest (or t_max); InputError when the
  // controller cannot (naming why).
  virtual PassiveResult run(const ReducedModel& m, double target, const PassiveOptions& o) const = 0;
};

// What a controller does, so that callers never guess from its name.
struct ControllerSpec {
  std::string name;
  std::string description;
  bool needs_friction = false;  // refuses a passive joint without friction (it would never rest)
  // The PassiveOptions fields it reads besides the common ones (dt, tol_q, tol_v, t_max,
  // record_dt, friction, friction_tau, the active joint's limits and limit_margin, passive_stops).
  std::vector<std::string> options;
};

struct ControllerInfo {
  ControllerSpec spec;
  std::function<std::unique_ptr<PassiveController>()> make;
};

const std::vector<ControllerInfo>& controller_registry();
std::vector<std::string> controller_names();
// Throws InputError naming the registered controllers when `name` is not one of them.
const ControllerInfo& find_controller(const std::string& name);

}  // namespace freeswing
