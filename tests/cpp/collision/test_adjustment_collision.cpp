// The passive stage judged inside the adjustment's attempts (AdjustmentOptions::collision): an
// attempt whose motion collides is refused with the time and the pair, and when every attempt
// that reaches collides the stage fails, keeping a colliding motion as its finding (the treatment's
// order of attempts, with several joints, is tested on whole cases in tests/python). The contact
// is set up independently: an obstacle sphere centred on the end-effector at failure (FK), so
// the end link is in contact from t = 0 whatever moves.
#include <gtest/gtest.h>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/pipeline/adjustment.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::deg;

TEST(AdjustmentCollision, EveryAttemptThatReachesButCollidesIsRefusedWithTimeAndPair) {
  const Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = deg({115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988,
                                 -176.106940347});
  const Eigen::VectorXd dq = deg({0, 4, 0, 0, 0, 0, 0});  // deg/s as rad/s: J2 swinging at failure
  AdjustmentOptions o;
  o.passive.controller = "pd-shooting";
  o.passive.dt = 0.004;
  o.other_controllers = false;  // one controller, J1 alone (the paper's neighbour): test-sized
  o.active.kind = ActiveSpec::Kind::Joint;
  o.active.joints = {0};
  const double target = 94 * kRadPerDeg;
  AdjustmentResult free;
  ASSERT_TRUE(run_passive_stage(r, 1, q, dq, target, o, free)) << free.message;  // reached without obstacles

  CollisionSettings cs;
  cs.self = false;
  const CollisionWorld w(r, {{"tank", Shape::sphere(0.3, fk(r, q.data()).p)}}, cs);
  o.collision = &w;
  AdjustmentResult res;
  EXPECT_FALSE(run_passive_stage(r, 1, q, dq, target, o, res));
  const std::string refusal = "the passive-stage motion collides at t = 0 s: link L7 and obstacle 'tank'";
  int collided = 0;
  for (const auto& a : res.attempts) {
    EXPECT_FALSE(a.reached) << a.controller << " J" << a.active + 1;
    collided += a.message == refusal;
  }
  EXPECT_EQ(collided, 1);
  EXPECT_NE(res.message.find(refusal), std::string::npos) << res.message;
  // The motion kept is one that reached the target and collides.
  EXPECT_TRUE(res.passive.settled);
  EXPECT_TRUE(res.passive_collision_checked);
  EXPECT_FALSE(res.passive_collision.ok);
  EXPECT_EQ(res.passive_collision.time, 0.0);
  EXPECT_EQ(res.passive_collision.pair, "link L7 and obstacle 'tank'");
}
