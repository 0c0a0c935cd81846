// The wrist-distance bounds of a locked chain (ik/chain_reach.hpp) against brute force:
// every sampled configuration within the limits lies inside them, and the upper one is tight
// (the sampled maximum is within a few percent of the chain's length; random sampling misses
// the minimum by more, so only containment is checked there).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "ik/chain_reach.hpp"
#include "freeswing/core/kinematics.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::data;

namespace {

struct Case {
  const char* arm;
  int locked;  // 0-based
};

class WristBounds : public ::testing::TestWithParam<Case> {};

TEST_P(WristBounds, ContainSampledConfigurationsAndAreTight) {
  const Case c = GetParam();
  Robot r = Robot::from_file(data(c.arm));
  std::mt19937_64 g(5 + c.locked);
  Eigen::VectorXd q0 = test::random_q(r, g);
  const ReducedChain ch = reduce_chain(r, c.locked, q0(c.locked));
  double scale = 0;
  for (int k = 0; k <= ch.m; ++k) scale += ch.A[k].p.norm();
  const WristDistanceBounds b = wrist_distance_bounds(ch, 1e-3 * scale);
  ASSERT_LE(b.lo, b.hi);
  double dmin = INFINITY, dmax = 0;
  for (int t = 0; t < 5000; ++t) {
    Eigen::VectorXd q = test::random_q(r, g);
    q(c.locked) = q0(c.locked);
    const Frame T = fk(r, q.data());
    ASSERT_TRUE(b.admits(T)) << "configuration " << t;
    const double d = (T.p + T.R * b.w_tip - b.o1).norm();
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
  }
  EXPECT_LE(b.hi - dmax, 0.03 * scale);
  EXPECT_LE(b.lo, dmin);
  std::printf("  bounds [%.3f, %.3f] m, sampled [%.3f, %.3f], %d boxes\n", b.lo, b.hi, dmin, dmax,
              b.boxes);
}

INSTANTIATE_TEST_SUITE_P(Arms, WristBounds,
                         ::testing::Values(Case{"robots/ssrms_bupt.yaml", 2},
                                           Case{"robots/ssrms_bupt.yaml", 3},
                                           Case{"robots/ssrms_bupt.yaml", 4},
                                           Case{"robots/canadarm2.yaml", 3},
                                           Case{"robots/kuka_iiwa14.yaml", 1},
                                           Case{"robots/kuka_iiwa14.yaml", 3}));

}  // namespace
