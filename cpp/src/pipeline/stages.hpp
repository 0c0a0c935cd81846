#pragma once
// The treatment's stages, private to the pipeline: treat() (treatment.cpp) runs them in order,
// the adjustment's in adjustment_stage.cpp, the tasks' in task_stage.cpp. Each takes the
// scenario's options and the earlier stages' typed results, fills its own part of the
// TreatmentResult, and returns false where the treatment ends there (R.status and R.message say
// why).
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "freeswing/pipeline/treatment.hpp"

namespace freeswing::stages {

struct Stopwatch {
  using Clock = std::chrono::steady_clock;
  Clock::time_point t0 = Clock::now();
  double lap() {
    const auto t = Clock::now();
    const double s = std::chrono::duration<double>(t - t0).count();
    t0 = t;
    return s;
  }
};

// What every stage reads of the run: the scenario, the run's options, and the clock of
// R.stage_times (one lap per stage, from the run's start).
struct Run {
  const Scenario& s;
  const TreatmentOptions& topt;
  Stopwatch sw;
  void progress(const char* stage, double f) const {
    if (topt.progress) topt.progress(stage, f);
  }
};

// The set-up: the robot, loaded once for the run (the collision world keeps a reference to it),
// and the failed joint (0-based).
struct Arm {
  Robot robot;
  int k;
};

// The reduced model and the options every adjustment attempt starts from; the healthy joints'
// reachable bands, computed on demand (reachable()).
struct Dynamics {
  AdjustmentOptions ao;
  ReducedModel model;
  double mu;  // the passive joint's friction
  std::vector<ActiveJointBand> bands{};
  bool bands_done = false;
  const std::vector<ActiveJointBand>& reachable(const Run& run, const Arm& arm, TreatmentResult& R);
};

// The lock-angle study's options as the study left them (its re-choices use them), and the
// cyclic joint's band.
struct Study {
  LockAngleOptions lo;
  IkOptions iko;
  bool cyclic = false;
  AngleIntervals cyclic_band;
  // Where the joint ends untreated: a cyclic one where it coasts to, another at its angle at
  // failure (the reference of the re-choice after a collision).
  double rest_angle = 0;
  // The angles the adjustment's re-choices leave the lock angle to (the study's own: all).
  double allow_lo = -INFINITY, allow_hi = INFINITY;
};

// "collides at t = 12.3 s: link L3 and obstacle 'truss'" for a motion that collides.
std::string motion_message(const CollisionWorld& w, const MotionCheck& m);

// An adjustment stage's motion, given as its written series (times t, configurations Q): the
// arm has to make it, so a contact anywhere along it makes the treatment infeasible (exit 3),
// the message naming the stage, the time and the pair. Writes the check (closest approach) to
// `out` either way.
bool stage_collides(const CollisionWorld& w, const std::string& stage, const std::vector<double>& t,
                    const std::vector<Eigen::VectorXd>& Q, MotionCheck& out, std::string& pair,
                    TreatmentResult& R);

// 2. The underactuated adjustment (adjustment_stage.cpp): the passive joint brought to the
// study's angle, or to one re-chosen where the healthy joints can bring it.
bool adjustment_stage(Run& run, const Arm& arm, const CollisionWorld& world, Dynamics& dyn, Study& study,
                      TreatmentResult& R);

// 5–6. Planning and the joint trajectory of every task (task_stage.cpp).
void task_stage(Run& run, const Arm& arm, const CollisionWorld& world, TreatmentResult& R);

}  // namespace freeswing::stages
