// Flight-style: after start-up, the control loop allocates nothing — the heap
// allocations of a whole adjustment do not grow with the number of control steps.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "freeswing/pipeline/scenario.hpp"
#include "freeswing/dynamics/underactuated.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {

long allocations_of_adjustment(const std::string& controller, double dt, double target_deg) {
  const Scenario s = load_scenario(test::data("scenarios/paper_j2.yaml"));
  const Robot robot = Robot::from_file(s.robot_path, s.robot_chain);
  ReducedModel model(robot, 1, s.q_at_failure, ActiveSide::Front, Eigen::Vector3d::Zero(), s.dq_at_failure);
  PassiveOptions o;
  o.controller = controller;
  o.dt = dt;
  long n;
  PassiveResult r;
  {
    test::CountAllocs count;
    r = adjust_passive(model, target_deg * M_PI / 180, o);
    n = count.count();
  }
  EXPECT_TRUE(r.settled) << controller << " dt " << dt;
  return n;
}

}  // namespace

TEST(ControlLoop, AllocationsDoNotGrowWithSteps) {
  // pd-shooting from this state reaches 93.4–102° within J1's rate limits, pfl also 92°.
  for (auto [ctl, target] : {std::pair<const char*, double>{"pfl", 92.0}, {"pd-shooting", 95.0}}) {
    allocations_of_adjustment(ctl, 1e-3, target);  // the first call builds the controller registry (static)
    const long a = allocations_of_adjustment(ctl, 1e-3, target);
    const long b = allocations_of_adjustment(ctl, 0.5e-3, target);  // twice the control steps
    // Thousands more steps, at most a couple more allocations (start-up differs by the
    // duration-dependent buffer sizes): nothing is allocated per control step.
    EXPECT_LE(std::abs(b - a), 2) << ctl << ": " << a << " and " << b << " allocations";
    EXPECT_LT(a, 100) << ctl;  // start-up only: buffers reserved once
  }
}
