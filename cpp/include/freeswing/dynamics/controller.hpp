#pragma once
// The passive-joint controllers of the underactuated stage (docs/method.md §5), in the planners'
// registry shape: every controller behind one interface, found by name in a registry that also
// says what each one needs (ControllerSpec). A new controller is one file in cpp/src/dynamics/
// (a PassiveController subclass and a factory function) plus one entry in
// controller_registry.cpp.
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "freeswing/core/registry.hpp"
#include "freeswing/dynamics/ocp.hpp"
#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing {

class PassiveController {
 public:
  virtual ~PassiveController() = default;
  // Options are validated by adjust_passive(). Drives the active joint of m until the passive
  // joint is braked at target and the active joint is at rest (or t_max).
  // When it cannot (no set-point reaches the target, a limit would be exceeded, ...), it returns
  // a result whose `refusal` says why, or throws passive::Refusal{why} from inside its loop
  // (cpp/src/dynamics/passive_loop.hpp), which adjust_passive() turns into that same result. It throws
  // InputError only for bad input (an option out of range): adjust_passive() and the treatment
  // pass an InputError on, they never make an outcome of one.
  virtual PassiveResult run(const ReducedModel& m, double target, const PassiveOptions& o) const = 0;
  // Several active joints on the whole arm (ControllerSpec::several_joints); the others refuse.
  virtual PassiveResult run_several(const SeveralJointsProblem& p) const;
};

// A controller of several joints at once (ControllerSpec::several_joints: cruise, ocp) whose motion
// is one function of the whole-arm problem: it refuses the 2-DOF call, and a passive::Refusal from
// `solve` becomes the result's refusal, the controller named (never an exception: the contract above).
class SeveralJointsController : public PassiveController {
 public:
  using Solve = PassiveResult (*)(const SeveralJointsProblem&);
  SeveralJointsController(std::string name, Solve solve) : name_(std::move(name)), solve_(solve) {}
  PassiveResult run(const ReducedModel& m, double target, const PassiveOptions& o) const override;
  PassiveResult run_several(const SeveralJointsProblem& p) const override;

 private:
  std::string name_;
  Solve solve_;
};

// A parameter a controller declares for itself (as OMPL planners do with declareParam): the
// scenario's adjustment.params and PassiveOptions::params are checked against it by the registry.
struct ControllerParam {
  std::string name;
  double default_value = 0;
  double lo = -INFINITY, hi = INFINITY;  // the accepted range, inclusive
  std::string description;
};

// What a controller does, so that callers never guess from its name.
struct ControllerSpec {
  std::string name;
  std::string description;
  bool needs_friction = false;  // refuses a passive joint without friction (it would never rest)
  // The PassiveOptions fields it reads besides the common ones (dt, tol_q, tol_v, t_max,
  // record_dt, friction, friction_tau, the active joint's limits and limit_margin, passive_stops).
  std::vector<std::string> options;
  // Its settling angle is a function of the active joint's set-point that settling_angle() scans
  // (underactuated.hpp): when it cannot reach a target, treat() re-chooses the lock angle within
  // the range the scan reaches.
  bool settling_scan = false;
  std::vector<ControllerParam> params;  // its own parameters (PassiveOptions::params)
  // Drives several joints at once on the whole arm (run_several): active: [J3, J5] | all, and
  // auto once every single joint has failed; not tried as a single-joint controller by auto.
  bool several_joints = false;
};

using ControllerInfo = RegistryEntry<ControllerSpec, PassiveController>;

const std::vector<ControllerInfo>& controller_registry();
std::vector<std::string> controller_names();
// Throws InputError naming the registered controllers when `name` is not one of them.
const ControllerInfo& find_controller(const std::string& name);
// Adds a controller at run time (a plugin, a test), or replaces the one of the same name. Not
// thread-safe: register before any stage runs.
void register_controller(ControllerInfo info);
// The parameters `given` (name -> value) checked against the spec's declared ones (unknown name,
// out of range: InputError "<field>.<name>: ..."), with the defaults of those not given.
std::map<std::string, double> controller_params(const ControllerSpec& spec, const std::map<std::string, double>& given,
                                                const std::string& field);

}  // namespace freeswing
