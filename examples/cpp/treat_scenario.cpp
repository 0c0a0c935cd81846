// The C++ API from its public headers alone: load a robot and a scenario, run the treatment's
// pipeline up to the adjustment (StopAfter) and print what each stage decided. Run from the
// source tree (ctest does): examples/cpp/treat_scenario [scenario.yaml]
// The test-sized default: the paper's case at 3 000 samples per angle over 86-98 deg.
#include <cmath>
#include <cstdio>
#include <string>

#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/robot.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/pipeline/scenario.hpp"
#include "freeswing/pipeline/treatment.hpp"

int main(int argc, char** argv) {
  using namespace freeswing;
  const std::string path = argc > 1 ? argv[1] : "data/scenarios/paper_j2.yaml";
  try {
    Scenario s = load_scenario(path, "data");
    if (argc <= 1) {  // test-sized
      s.lock_angle.samples = 3000, s.lock_angle.seeds = 1, s.lock_angle.step = 4 * kRadPerDeg;
      s.lock_angle.range = std::make_pair(86 * kRadPerDeg, 98 * kRadPerDeg);
      s.adjustment.dt = 0.004;
    }
    const Robot robot = Robot::from_file(s.robot_path, s.robot_chain);
    TreatmentOptions o;
    o.stop_after = StopAfter::Adjustment;
    const TreatmentResult r = treat(s, o);
    std::printf("%s, %s fails: %s after the %s\n", robot.name().c_str(), s.failed_joint.c_str(),
                to_string(r.outcome), to_string(r.stage));
    if (!r.lock.ok) return 3;
    std::printf("lock angle %.1f deg (set A %lld, B %lld, C %lld); braked at %.2f deg\n",
                r.lock.best_angle * kDegPerRad, static_cast<long long>(r.lock.set_a_count),
                static_cast<long long>(r.lock.set_b_count), static_cast<long long>(r.lock.set_c_count),
                r.lock_angle * kDegPerRad);
    // The arm ends where it was: the end-effector pose at failure, up to the controller's tolerance.
    const Frame end = fk(robot, r.q_final.data());
    std::printf("end-effector %.3g m from its position at failure\n", (end.p - r.pose_at_failure.p).norm());
    return r.outcome == Outcome::Done ? 0 : 3;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
