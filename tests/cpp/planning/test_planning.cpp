// The planner registry and plan() from C++ (the Python suite checks optimality against Dijkstra).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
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
  // A start in an unreachable cell: infeasible (no search), not bad input.
  const PlanResult none = plan("astar", PlanMap{g, u.data()}, q);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.infeasible.find("start: "), 0u) << none.infeasible;
  EXPECT_NE(none.infeasible.find("unreachable cell"), std::string::npos) << none.infeasible;
  q.start.x() = NAN;
  EXPECT_THROW(plan("astar", PlanMap{g, u.data()}, q), InputError);  // not a point: bad input
}

TEST(Planning, CornerCuttingTraversalStepsDiagonalsAtOnce) {
  const GridSpec g = box(4);
  int n = 0;
  traverse_segment_crossing(g, g.center({0, 0, 0}), g.center({3, 3, 3}), [&](const Index3& i, std::int64_t, double, double) {
    EXPECT_EQ(i[0], n);
    EXPECT_EQ(i[1], n);
    EXPECT_EQ(i[2], n);
    ++n;
    return true;
  });
  EXPECT_EQ(n, 4);
}

namespace {
// Brute force, independent of the traversal: the closed cell box (grown by eps cells) meets the
// segment iff the slab intervals of t intersect within [0, 1].
bool segment_meets_cell(const GridSpec& g, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                        const Index3& c, double eps) {
  double lo = 0, hi = 1;
  for (int a = 0; a < 3; ++a) {
    const double u0 = (p0(a) - g.origin(a)) / g.cell, d = (p1(a) - p0(a)) / g.cell;
    const double b0 = c[a] - eps, b1 = c[a] + 1 + eps;
    if (d == 0) {
      if (u0 < b0 || u0 > b1) return false;
      continue;
    }
    double t0 = (b0 - u0) / d, t1 = (b1 - u0) / d;
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0), hi = std::min(hi, t1);
  }
  return lo <= hi;
}

std::set<std::int64_t> touched(const GridSpec& g, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  std::set<std::int64_t> v;
  EXPECT_TRUE(traverse_segment_touching(g, a, b, [&](const Index3& i, std::int64_t f, double t0, double t1) {
    EXPECT_EQ(g.flat(i), f);
    EXPECT_LE(t0, t1);
    EXPECT_TRUE(v.insert(f).second) << "cell visited twice";
    return true;
  }));
  return v;
}

std::set<std::int64_t> brute(const GridSpec& g, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double eps) {
  std::set<std::int64_t> v;
  for (std::int64_t f = 0; f < g.size(); ++f)
    if (segment_meets_cell(g, a, b, g.unflat(f), eps)) v.insert(f);
  return v;
}
}  // namespace

TEST(Planning, ConservativeTraversalVisitsEveryTouchedCell) {
  const GridSpec g = box(5);
  // Centre-to-centre moves of every 26-connected kind, and lines through faces, edges, corners.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cell(0, 4), off(-2, 2);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int trial = 0; trial < 400; ++trial) {
    Eigen::Vector3d a, b;
    if (trial % 2 == 0) {  // cell centres (the planners' waypoints): diagonals through edges/corners
      Index3 i{cell(rng), cell(rng), cell(rng)}, j = i;
      for (int k = 0; k < 3; ++k) j[k] = std::clamp<std::int64_t>(i[k] + off(rng), 0, 4);
      if (i == j) continue;
      a = g.center(i), b = g.center(j);
    } else {               // random points, some axes snapped to a cell face
      for (int k = 0; k < 3; ++k) a(k) = uni(rng) * 5, b(k) = uni(rng) * 5;
      if (trial % 3 == 0) a(trial % 3) = b(trial % 3) = std::floor(a(trial % 3));
      if (trial % 5 == 0) a = a.array().floor();
      a = g.origin + g.cell * a, b = g.origin + g.cell * b;
    }
    const auto v = touched(g, a, b);
    const auto exact = brute(g, a, b, 1e-12), grown = brute(g, a, b, 1e-7);
    // Every cell the segment really touches is visited, and nothing farther than 1e-7 cells.
    for (auto f : exact) EXPECT_TRUE(v.count(f)) << "missed cell " << f << " in trial " << trial;
    for (auto f : v) EXPECT_TRUE(grown.count(f)) << "extra cell " << f << " in trial " << trial;
  }
  // A corner diagonal between centres touches the 2×2×2 block: 4 + 3·6 cells along (0,0,0)→(3,3,3).
  EXPECT_EQ(touched(g, g.center({0, 0, 0}), g.center({3, 3, 3})).size(), 22u);
  EXPECT_EQ(touched(g, g.center({1, 1, 1}), g.center({2, 2, 1})).size(), 4u);  // an edge: 2 + 2
}

TEST(Planning, ConservativeDiagonalNeedsTheCellsBesideIt) {
  const GridSpec g = box(3);
  std::vector<float> u(g.size(), 2.0f);
  // Block every cell except those of z = 1 on the diagonal (0,0,1) → (1,1,1) → (2,2,1), and the
  // two cells beside the first edge (1,0,1) and (0,1,1) are below u_min.
  for (std::int64_t f = 0; f < g.size(); ++f) u[f] = 0.5f;
  for (int k = 0; k < 3; ++k) u[g.flat(k, k, 1)] = 2.0f;
  PlanRequest q;
  q.start = g.center({0, 0, 1});
  q.goal = g.center({2, 2, 1});
  q.corner_cutting = true;
  const PlanResult cut = plan("astar-ikpi", PlanMap{g, u.data()}, q);
  ASSERT_TRUE(cut.found);
  EXPECT_EQ(cut.cells_below_u_min, 0);
  q.corner_cutting = false;
  EXPECT_FALSE(plan("astar-ikpi", PlanMap{g, u.data()}, q).found);
  // Measured conservatively, the corner-cutting path touches the four cells beside it.
  const PathMeasures pm = measure_path(PlanMap{g, u.data()}, cut.waypoints, 5.0, 1.2);
  EXPECT_EQ(pm.cells_below_u_min, 4);
  EXPECT_NEAR(pm.min_ikpi, 0.5, 1e-6);
}
