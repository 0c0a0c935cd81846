// The planner registry and plan() from C++ (the Python suite checks optimality against Dijkstra).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "freeswing/core/error.hpp"
#include "freeswing/planning/planner.hpp"
#include "freeswing/planning/voxel_traversal.hpp"

using namespace freeswing;

namespace {
GridSpec box(std::int64_t n) {
  GridSpec g;
  g.origin = Eigen::Vector3d(-1, 0, 2);
  g.cell = 0.5;
  g.shape = {n, n, n};
  return g;
}
}  // namespace

TEST(Planning, RegistryHasTheIssuePlanners) {
  const auto names = planner_names();
  for (const char* n : {"astar", "astar-ikpi", "ompl:RRTstar", "ompl:PRMstar", "ompl:BITstar", "ompl:InformedRRTstar"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_THROW(find_planner("nope"), InputError);
}

TEST(Planning, StraightCorridorIsTheShortestPath) {
  const GridSpec g = box(6);
  std::vector<float> u(g.size(), 2.0f);
  PlanRequest q;
  q.start = g.center({0, 2, 3});
  q.goal = g.center({5, 2, 3});
  const PlanResult r = plan("astar-ikpi", PlanMap{g, u.data()}, q);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.length_m, 2.5, 1e-12);                      // five face steps of 0.5 m
  EXPECT_NEAR(r.search_cost, 2.5 + 5 * (5.0 / 2.0), 1e-5);  // + r/U per entered cell
  EXPECT_NEAR(r.cost, 2.5 * (1 + 5.0 / 2.0), 1e-12);
  EXPECT_EQ(r.cells_passed, 6);
  EXPECT_EQ(r.cells_below_u_min, 0);
}

TEST(Planning, WallMeansNoPathNotAnError) {
  const GridSpec g = box(6);
  std::vector<float> u(g.size(), 2.0f);
  for (std::int64_t iy = 0; iy < 6; ++iy)
    for (std::int64_t iz = 0; iz < 6; ++iz) u[g.flat(3, iy, iz)] = 1.0f;  // below u_min
  PlanRequest q;
  q.start = g.center({0, 2, 3});
  q.goal = g.center({5, 2, 3});
  EXPECT_FALSE(plan("astar-ikpi", PlanMap{g, u.data()}, q).found);
  EXPECT_TRUE(plan("astar", PlanMap{g, u.data()}, q).found);  // the traditional A* ignores u_min
  u[g.flat(0, 2, 3)] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(plan("astar", PlanMap{g, u.data()}, q), InputError);  // start unreachable
}

TEST(Planning, TraversalStepsDiagonalsAtOnce) {
  const GridSpec g = box(4);
  int n = 0;
  traverse_segment(g, g.center({0, 0, 0}), g.center({3, 3, 3}), [&](const Index3& i, std::int64_t, double, double) {
    EXPECT_EQ(i[0], n);
    EXPECT_EQ(i[1], n);
    EXPECT_EQ(i[2], n);
    ++n;
    return true;
  });
  EXPECT_EQ(n, 4);
}
