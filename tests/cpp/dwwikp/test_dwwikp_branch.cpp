// The fixed-attitude-branch DWWIKP against the kinematics (FK of every stored configuration), the
// all-branch fixed-attitude map (subset, U ≥ min over all), Newton tracking between neighbouring
// cells written here, thread-count independence and its input errors.
#include <gtest/gtest.h>

#include <cstring>

#include "freeswing/core/units.hpp"
#include "freeswing/dwwikp/dwwikp.hpp"
#include "freeswing/dwwikp/dwwikp_branch.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/parallel.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {

const double kLocked = 92 * kRadPerDeg;

struct BranchMap : ::testing::Test {
  Robot robot = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  Eigen::VectorXd q0;  // the paper's locked configuration (J2 at 92°)
  Frame F0;
  MapOptions opt;

  void SetUp() override {
    q0.resize(7);
    q0 << 114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61;
    q0 *= kRadPerDeg;
    F0 = fk(robot, q0.data());
    // A 8 x 8.5 x 8 m box around the start (4352 cells of 0.5 m), fixed ranges: no range pass.
    opt.has_box = true;
    opt.box_lo = F0.p + Eigen::Vector3d(-4, -4.25, -4);
    opt.box_hi = F0.p + Eigen::Vector3d(4, 4.25, 4);
    opt.has_ranges = true;
    opt.ranges.manipulability = {2.1e-7, 215.3};
    opt.ranges.condition_number = {4.43, 7.04e7};
    opt.ranges.min_singular_value = {7.9e-8, 0.99993};
    opt.cell = 0.5;
    opt.chunk = 1000;  // several chunks
    opt.branch_start = q0;
  }
  DwwikpMap build(MapMode mode) {
    MapOptions o = opt;
    o.mode = mode;
    return build_dwwikp(robot, 1, kLocked, F0.R, o);
  }
  Eigen::VectorXd q_of(const DwwikpMap& m, std::int64_t c) const {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q(i) = m.branch_q[c * 7 + i];
    return q;
  }
};

}  // namespace

TEST_F(BranchMap, EveryCellHoldsAnIkSolutionAtItsCentre) {
  const DwwikpMap m = build(MapMode::FixedAttitudeBranch);
  ASSERT_EQ(m.joints, 7);
  ASSERT_EQ(m.branch_q.size(), m.grid.size() * 7);
  std::int64_t reached = 0;
  for (std::int64_t c = 0; c < m.grid.size(); ++c) {
    if (std::isnan(m.ikpi[c])) {
      EXPECT_TRUE(std::isnan(m.branch_q[c * 7]));
      continue;
    }
    ++reached;
    const Eigen::VectorXd q = q_of(m, c);
    EXPECT_EQ(q(1), static_cast<float>(kLocked));
    const Frame F = fk(robot, q.data());
    // float storage: ~1e-7 rad per joint on ~15 m of arm. The start cell holds the start
    // configuration itself, at its own end-effector position (not the centre).
    const Eigen::Vector3d at = c == m.branch.start_cell ? F0.p : m.grid.center(m.grid.unflat(c));
    ASSERT_LT((F.p - at).norm(), 2e-5) << "cell " << c;
    if (c == m.branch.start_cell) EXPECT_LT((q - q0).cwiseAbs().maxCoeff(), 1e-6);
    ASSERT_LT((F.R - F0.R).norm(), 2e-6);
    for (int i = 0; i < 7; ++i) {
      EXPECT_GE(q(i), robot.joints()[i].lower - 1e-6);
      EXPECT_LE(q(i), robot.joints()[i].upper + 1e-6);
    }
    // The value is the IKPI of the stored configuration.
    const double u = ikpi(degraded_indices(robot, q.data(), JointMask(2), 0.0), m.normalization);
    EXPECT_NEAR(m.ikpi[c], u, 1e-4);
    EXPECT_GE(m.count[c], 1);
  }
  EXPECT_GT(reached, 500);
  // The start cell holds the start configuration at its own end-effector position.
  Index3 si;
  ASSERT_TRUE(m.grid.locate(F0.p, si));
  EXPECT_EQ(m.branch.start_cell, m.grid.flat(si));
  EXPECT_TRUE(m.branch.start_continued);
  EXPECT_LT(m.branch.start_distance, 1e-8);
  EXPECT_NEAR(m.branch.max_step, default_branch_max_step(0.5, arm_reach(robot)), 1e-15);
  EXPECT_NEAR(m.branch.max_step, 25 * kRadPerDeg, 0.1 * kRadPerDeg);  // the reference arm: 25° at 0.5 m
}

TEST_F(BranchMap, NeighboursAreCloseAndNewtonTracksBetweenThem) {
  const DwwikpMap m = build(MapMode::FixedAttitudeBranch);
  const double thr = m.branch.max_step;
  std::int64_t pairs = 0, tracked = 0;
  for (std::int64_t c = 0; c < m.grid.size(); ++c) {
    if (std::isnan(m.ikpi[c])) continue;
    const Index3 i = m.grid.unflat(c);
    const Eigen::VectorXd qa = q_of(m, c);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Index3 j{i[0] + dx, i[1] + dy, i[2] + dz};
          if (!m.grid.inside(j) || m.grid.flat(j) <= c || std::isnan(m.ikpi[m.grid.flat(j)])) continue;
          const Eigen::VectorXd qb = q_of(m, m.grid.flat(j));
          // The step bounds the joint change per cell width of centre distance: a face, edge or
          // corner neighbour (1, √2, √3 cells away) within 1, √2, √3 steps.
          ASSERT_LT((qa - qb).cwiseAbs().maxCoeff(), thr * std::sqrt(dx * dx + dy * dy + dz * dz) + 1e-5);
          ++pairs;
          // Newton along the segment between the centres, written here (the follower's method):
          // 20 steps from a's configuration must arrive at b's.
          Eigen::VectorXd q = qa;
          const Eigen::Vector3d pa = m.grid.center(i), pb = m.grid.center(j);
          bool ok = true;
          for (int k = 1; k <= 20 && ok; ++k) {
            const Eigen::Vector3d p = pa + (k / 20.0) * (pb - pa);
            for (int it = 0; it < 50; ++it) {
              JacobianMat J;
              Frame F;
              jacobian(robot, q.data(), J, &F);
              Eigen::AngleAxisd aa(F0.R * F.R.transpose());
              Eigen::Matrix<double, 6, 1> e;
              e << p - F.p, aa.angle() * aa.axis();
              if (e.norm() < 1e-11) break;
              Eigen::Matrix<double, 6, 6> Jr;
              for (int a = 0, col = 0; a < 7; ++a)
                if (a != 1) Jr.col(col++) = J.col(a);
              const Eigen::Matrix<double, 6, 1> dq = Jr.fullPivLu().solve(e);
              for (int a = 0, col = 0; a < 7; ++a)
                if (a != 1) q(a) += dq(col++);
            }
            for (int a = 0; a < 7; ++a)
              ok = ok && q(a) >= robot.joints()[a].lower && q(a) <= robot.joints()[a].upper;
          }
          if (ok && (q - qb).cwiseAbs().maxCoeff() < 1e-5) ++tracked;
        }
  }
  EXPECT_GT(pairs, 3000);
  // Tree edges are tracked by construction; the other neighbour pairs are only distance-checked.
  // Measured: every pair of this map is tracked; allow 0.5 % for the distance-only pairs.
  EXPECT_GE(tracked, pairs - pairs / 200) << tracked << " of " << pairs;
}

TEST_F(BranchMap, SubsetOfTheAllBranchMapAndNeverBelowItsMinimum) {
  const DwwikpMap b = build(MapMode::FixedAttitudeBranch);
  const DwwikpMap f = build(MapMode::FixedAttitude);
  ASSERT_EQ(b.grid.size(), f.grid.size());
  opt.branch_per_cell = true;
  const DwwikpMap p = build(MapMode::FixedAttitudeBranch);
  opt.branch_per_cell = false;
  EXPECT_FALSE(b.branch.per_cell);
  EXPECT_TRUE(p.branch.per_cell);
  std::int64_t nb = 0, nf = 0;
  for (std::int64_t c = 0; c < b.grid.size(); ++c) {
    // Newton continuation between neighbours gives the per-cell all-solutions branch.
    EXPECT_EQ(b.count[c], std::isnan(b.ikpi[c]) ? 0 : 1);
    EXPECT_EQ(p.count[c], f.count[c]);
    EXPECT_EQ(std::isnan(b.ikpi[c]), std::isnan(p.ikpi[c])) << "cell " << c;
    // (the start cell: the start configuration at its own position, per-cell at the centre)
    const bool start = c == b.branch.start_cell;
    for (int i = 0; i < b.joints && !std::isnan(b.ikpi[c]) && !start; ++i)
      EXPECT_NEAR(b.branch_q[c * b.joints + i], p.branch_q[c * p.joints + i], 1e-5);
    nf += !std::isnan(f.ikpi[c]);
    if (std::isnan(b.ikpi[c])) continue;
    ++nb;
    ASSERT_FALSE(std::isnan(f.ikpi[c])) << "cell " << c;
    if (!start) EXPECT_GE(b.ikpi[c], f.ikpi[c]);
  }
  EXPECT_GT(nb, 0);
  EXPECT_LT(nb, nf);  // the arm cannot reach every cell on one branch
  EXPECT_TRUE(f.branch_q.empty());
}

TEST_F(BranchMap, SameForAnyThreadCountAndChunk) {
  set_num_threads(1);
  const DwwikpMap a = build(MapMode::FixedAttitudeBranch);
  set_num_threads(2);
  opt.chunk = 777;
  const DwwikpMap b = build(MapMode::FixedAttitudeBranch);
  set_num_threads(0);
  ASSERT_EQ(a.ikpi.size(), b.ikpi.size());
  EXPECT_EQ(0, std::memcmp(a.ikpi.data(), b.ikpi.data(), a.ikpi.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.branch_q.data(), b.branch_q.data(), a.branch_q.size() * sizeof(float)));
  EXPECT_EQ(a.count, b.count);
}

TEST_F(BranchMap, InputErrorsNameTheArgument) {
  auto msg = [&](MapOptions o) {
    o.mode = MapMode::FixedAttitudeBranch;
    try {
      return build_dwwikp(robot, 1, kLocked, F0.R, o).infeasible;  // a finding: the result says it
    } catch (const InputError& e) {
      return "bad input: " + std::string(e.what());
    }
  };
  MapOptions o = opt;
  o.branch_start.resize(0);
  EXPECT_NE(msg(o).find("branch_start"), std::string::npos);
  o = opt;
  o.branch_start(1) = 80 * kRadPerDeg;
  EXPECT_NE(msg(o).find("locked angle"), std::string::npos);
  o = opt;
  o.box_lo = F0.p + Eigen::Vector3d(1, 1, 1);  // the start lies outside the box
  o.box_hi = F0.p + Eigen::Vector3d(3, 3, 3);
  EXPECT_EQ(msg(o).find("branch_start: its end-effector"), 0u) << msg(o);  // infeasible, not bad input
  o = opt;
  o.memory_cap_bytes = 4352 * 40.0;  // the layers fit, not the search and solutions
  EXPECT_NE(msg(o).find("box/cell"), std::string::npos);
  o.memory_cap_bytes = 4352 * 74.0;  // layers and search fit (72 B/cell), the IK solutions do not
  EXPECT_NE(msg(o).find("memory_cap"), std::string::npos);
  o = opt;
  o.branch_max_step = -1;
  EXPECT_NE(msg(o).find("branch_max_step"), std::string::npos);
  EXPECT_EQ(parse_map_mode("fixed-attitude-branch"), MapMode::FixedAttitudeBranch);
  EXPECT_STREQ(map_mode_name(MapMode::FixedAttitudeBranch), "fixed-attitude-branch");
}
