// reachable_bands_on_demand: the study asks for the bands only once its set B is not empty, and
// then chooses exactly as with the same bands given up front (the brute-force equivalent).
#include <gtest/gtest.h>

#include <cmath>

#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/ik/locked_arm.hpp"
#include "freeswing/lock_angle/lock_angle_study.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::deg;

namespace {

LockAngleOptions small_study() {
  LockAngleOptions o;
  o.step = 2 * kRadPerDeg;
  o.has_range = true, o.range_lo = 86 * kRadPerDeg, o.range_hi = 98 * kRadPerDeg;
  o.samples = 2000;
  o.seeds = 1;
  o.cell = 1.0;
  return o;
}

}  // namespace

TEST(LockAngleBandsOnDemand, AskedOnceAndEqualToBandsGivenUpFront) {
  const Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = deg({115.62, 76, 45.64, 105.43, -76.43, -82.05, -176.11});
  const std::vector<std::pair<double, double>> bands{{85 * kRadPerDeg, 91 * kRadPerDeg}};
  LockAngleOptions given = small_study();
  given.reachable_bands = bands;
  const LockAngleResult ref = lock_angle_study(r, 1, fk(r, q.data()), q, given);
  ASSERT_TRUE(ref.ok) << ref.message;

  LockAngleOptions lazy = small_study();
  int calls = 0;
  lazy.reachable_bands_on_demand = [&] { ++calls; return bands; };
  const LockAngleResult res = lock_angle_study(r, 1, fk(r, q.data()), q, lazy);
  EXPECT_EQ(calls, 1);
  ASSERT_TRUE(res.ok) << res.message;
  EXPECT_EQ(res.best_angle, ref.best_angle);
  EXPECT_TRUE(res.reachable_bands_given);
  ASSERT_EQ(res.candidates.size(), ref.candidates.size());
  for (size_t c = 0; c < res.candidates.size(); ++c) {
    EXPECT_EQ(res.candidates[c].reachable, ref.candidates[c].reachable);
    // The membership itself, against the band directly.
    const double a = res.candidates[c].angle;
    EXPECT_EQ(res.candidates[c].reachable, a >= bands[0].first - 1e-9 && a <= bands[0].second + 1e-9);
  }
}

TEST(LockAngleBandsOnDemand, NotAskedWhenSetBIsEmpty) {
  const Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = deg({115.62, 76, 45.64, 105.43, -76.43, -82.05, -176.11});
  LockAngleOptions o = small_study();
  o.threshold_rule = ThresholdRule::Absolute;
  o.w_min = 1e12;  // no configuration passes: set B is empty
  int calls = 0;
  o.reachable_bands_on_demand = [&] { ++calls; return std::vector<std::pair<double, double>>{}; };
  const LockAngleResult res = lock_angle_study(r, 1, fk(r, q.data()), q, o);
  EXPECT_FALSE(res.ok);
  EXPECT_GT(res.set_a.size(), 0u);
  EXPECT_EQ(res.set_b_count, 0);
  EXPECT_EQ(calls, 0);
}
