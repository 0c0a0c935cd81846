#pragma once
// How a treatment ended, said one way (as OMPL's PlannerStatus and Ruckig's Result): the outcome,
// the stage that decided it and the reason. Bad input is not an outcome: it is an InputError,
// thrown before any stage's work.
#include <string>

namespace freeswing {

enum class Outcome {
  Done,        // every stage asked for succeeded
  Infeasible,  // a well-formed problem without a solution (the app's exit status 3)
};

// The stages of the treatment, in order (StopAfter selects the last one to run).
enum class Stage {
  StateAtFailure,  // the configuration at failure already collides
  LockAngle,       // the lock-angle study
  Adjustment,      // the underactuated adjustment of the passive joint
  Healthy,         // the healthy-joint stage
  Map,             // the DWWIKP map
  Planning,        // a task's path
  Trajectory,      // a task's joint trajectory
};

const char* to_string(Outcome o);
const char* to_string(Stage s);

}  // namespace freeswing
