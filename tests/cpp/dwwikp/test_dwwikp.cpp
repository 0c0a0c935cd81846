// IKPI (hand-computed cases, bounds, monotonicity) and the monte-carlo DWWIKP against a
// brute-force per-cell reduction written here.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "freeswing/dwwikp/dwwikp.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/parallel.hpp"
#include "freeswing/core/sampling.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {

IkpiNormalization norm(KappaScale k = KappaScale::Log) {
  IkpiNormalization n;
  n.manipulability = {0, 100};
  n.condition_number = {1, 1e4};
  n.min_singular_value = {0, 1};
  n.kappa_scale = k;
  return n;
}

const double kLocked = 92 * M_PI / 180;

}  // namespace

TEST(Ikpi, HandComputedCases) {
  // log: N(κ=100) = log 100 / log 1e4 = 0.5 → u = 0.5 + 0.5 + 0.5.
  EXPECT_NEAR(ikpi({50, 100, 0.5}, norm()), 1.5, 1e-14);
  // linear: N(κ=100) = 99 / 9999.
  EXPECT_NEAR(ikpi({50, 100, 0.5}, norm(KappaScale::Linear)), 2.0 - 99.0 / 9999.0, 1e-14);
  EXPECT_EQ(ikpi({100, 1, 1}, norm()), 3.0);  // best of everything
  EXPECT_EQ(ikpi({0, INFINITY, 0}, norm()), 0.0);  // singular: κ = ∞ → κ term 0
  EXPECT_EQ(ikpi({1e9, 0.5, 7}, norm()), 3.0);     // clamped above the ranges
}

TEST(Ikpi, BoundsAndMonotonicity) {
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> U(-0.5, 1.5);
  for (KappaScale k : {KappaScale::Log, KappaScale::Linear}) {
    const IkpiNormalization n = norm(k);
    for (int t = 0; t < 20000; ++t) {
      DegradedIndices d{100 * U(g), std::pow(10.0, 5 * U(g)), U(g)};
      d.manipulability = std::max(0.0, d.manipulability);
      d.min_singular_value = std::max(0.0, d.min_singular_value);
      const double u = ikpi(d, n);
      ASSERT_GE(u, 0.0);
      ASSERT_LE(u, 3.0);
      DegradedIndices a = d, b = d, c = d;
      a.manipulability += 5;
      b.condition_number *= 1.5;
      c.min_singular_value += 0.05;
      EXPECT_GE(ikpi(a, n), u);  // better w → no worse
      EXPECT_LE(ikpi(b, n), u);  // worse κ → no better
      EXPECT_GE(ikpi(c, n), u);
      // Strictly inside every range, each index moves u.
      if (d.manipulability > 1 && d.manipulability < 90 && d.condition_number > 2 &&
          d.condition_number < 5e3 && d.min_singular_value > 0.01 && d.min_singular_value < 0.9) {
        EXPECT_GT(ikpi(a, n), u);
        EXPECT_LT(ikpi(b, n), u);
        EXPECT_GT(ikpi(c, n), u);
      }
    }
  }
}

TEST(Ikpi, RangesFromSamplesAreMinMaxAndOrderIndependent) {
  std::mt19937_64 g(4);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<DegradedIndices> v(1000);
  for (auto& d : v) d = {U(g) * 200, 1 + U(g) * 1e6, U(g)};
  v[17].condition_number = INFINITY;  // a singular sample must not become the κ range
  IndexRangeAccumulator all, a, b;
  for (std::size_t i = 0; i < v.size(); ++i) {
    all.add(v[i]);
    (i % 3 ? a : b).add(v[i]);
  }
  b.merge(a);
  double wlo = 1e300, whi = -1, khi = -1;
  for (auto& d : v) {
    wlo = std::min(wlo, d.manipulability), whi = std::max(whi, d.manipulability);
    if (std::isfinite(d.condition_number)) khi = std::max(khi, d.condition_number);
  }
  const IkpiNormalization n = all.normalization(KappaScale::Log), m = b.normalization(KappaScale::Log);
  EXPECT_EQ(n.manipulability.lo, wlo);
  EXPECT_EQ(n.manipulability.hi, whi);
  EXPECT_EQ(n.condition_number.hi, khi);
  EXPECT_EQ(m.manipulability.lo, n.manipulability.lo);
  EXPECT_EQ(m.condition_number.hi, n.condition_number.hi);
  EXPECT_EQ(m.min_singular_value.hi, n.min_singular_value.hi);
  IndexRangeAccumulator one;
  one.add(v[0]);
  EXPECT_THROW(one.normalization(KappaScale::Log), InputError);
  IkpiNormalization bad = norm();
  bad.condition_number = {0, 10};
  EXPECT_THROW(bad.validate(), InputError);  // log κ needs lo > 0
}

class McMap : public ::testing::Test {
 protected:
  Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  MapOptions opt() const {
    MapOptions o;
    o.mode = MapMode::MonteCarlo;
    o.samples = 30000;
    o.seed = 5;
    o.cell = 1.0;
    o.chunk = 7000;  // several chunks, one partial
    return o;
  }
};

// Per-cell minima and counts against a brute-force reduction of the same samples.
TEST_F(McMap, MatchesBruteForceReduction) {
  MapOptions o = opt();
  const DwwikpMap m = build_dwwikp(r, 1, kLocked, Eigen::Matrix3d::Identity(), o);
  std::vector<double> lq(7, 0.0);
  lq[1] = kLocked;
  std::map<std::int64_t, std::pair<double, int>> ref;  // cell → (min u, count)
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (std::int64_t k = 0; k < o.samples; ++k) {
    double q[7];
    sample_configuration(r, 2u, lq.data(), o.seed, k, q);
    const Eigen::Vector3d p = fk(r, q).p;
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  for (int a = 0; a < 3; ++a) {  // the default box: the bbox snapped out to whole cells
    EXPECT_EQ(m.grid.origin(a), std::floor(lo(a)));
    EXPECT_EQ(m.grid.max_corner()(a), std::floor(hi(a)) + 1);
  }
  for (std::int64_t k = 0; k < o.samples; ++k) {
    double q[7];
    sample_configuration(r, 2u, lq.data(), o.seed, k, q);
    const Eigen::Vector3d p = fk(r, q).p;
    const double u = ikpi(degraded_indices(r, q, 2u), m.normalization);
    const std::int64_t c =
        m.grid.flat(std::int64_t(std::floor(p.x() - m.grid.origin.x())),
                    std::int64_t(std::floor(p.y() - m.grid.origin.y())),
                    std::int64_t(std::floor(p.z() - m.grid.origin.z())));
    auto it = ref.find(c);
    if (it == ref.end()) ref[c] = {u, 1};
    else it->second = {std::min(it->second.first, u), it->second.second + 1};
  }
  EXPECT_EQ(m.reachable_cells(), static_cast<std::int64_t>(ref.size()));
  std::int64_t total = 0;
  for (std::int64_t c = 0; c < m.grid.size(); ++c) {
    total += m.count[c];
    auto it = ref.find(c);
    if (it == ref.end()) {
      EXPECT_TRUE(std::isnan(m.ikpi[c]));
      EXPECT_EQ(m.count[c], 0);
    } else {
      EXPECT_EQ(m.ikpi[c], static_cast<float>(it->second.first));
      EXPECT_EQ(m.count[c], it->second.second);
    }
  }
  EXPECT_EQ(total, o.samples);
  EXPECT_DOUBLE_EQ(m.coverage_ratio(), double(o.samples) / m.grid.size());
}

TEST_F(McMap, MoreSamplesOnlyLowerMinimaAndAddCells) {
  MapOptions a = opt(), b = opt();
  a.has_box = b.has_box = true;  // same grid and ranges for both
  a.box_lo = b.box_lo = Eigen::Vector3d(-12, -12, -11);
  a.box_hi = b.box_hi = Eigen::Vector3d(12, 12, 12);
  a.has_ranges = b.has_ranges = true;
  a.ranges = b.ranges = norm();
  b.samples = 3 * a.samples;
  const DwwikpMap ma = build_dwwikp(r, 1, kLocked, Eigen::Matrix3d::Identity(), a);
  const DwwikpMap mb = build_dwwikp(r, 1, kLocked, Eigen::Matrix3d::Identity(), b);
  int lowered = 0;
  for (std::int64_t c = 0; c < ma.grid.size(); ++c) {
    if (std::isnan(ma.ikpi[c])) continue;
    ASSERT_FALSE(std::isnan(mb.ikpi[c]));
    ASSERT_LE(mb.ikpi[c], ma.ikpi[c]);
    ASSERT_GE(mb.count[c], ma.count[c]);
    lowered += mb.ikpi[c] < ma.ikpi[c];
  }
  EXPECT_GT(mb.reachable_cells(), ma.reachable_cells());
  EXPECT_GT(lowered, 100);
}

TEST_F(McMap, SameForAnyThreadCountChunkAndBuffering) {
  MapOptions o = opt();
  set_num_threads(1);
  const DwwikpMap a = build_dwwikp(r, 1, kLocked, Eigen::Matrix3d::Identity(), o);
  set_num_threads(2);
  o.chunk = 4096;
  o.sample_buffer_cap_bytes = 0;  // recompute the samples in the map pass
  const DwwikpMap b = build_dwwikp(r, 1, kLocked, Eigen::Matrix3d::Identity(), o);
  set_num_threads(0);
  ASSERT_EQ(a.grid.shape, b.grid.shape);
  for (std::int64_t c = 0; c < a.grid.size(); ++c) {
    ASSERT_EQ(std::isnan(a.ikpi[c]), std::isnan(b.ikpi[c]));
    if (std::isnan(a.ikpi[c])) continue;
    ASSERT_EQ(a.ikpi[c], b.ikpi[c]);
    ASSERT_EQ(a.count[c], b.count[c]);
    ASSERT_EQ(a.manipulability[c], b.manipulability[c]);
    ASSERT_EQ(a.condition_number[c], b.condition_number[c]);
    ASSERT_EQ(a.min_singular_value[c], b.min_singular_value[c]);
  }
}

TEST_F(McMap, MemoryCapIsCheckedWithAClearError) {
  MapOptions o = opt();
  o.has_box = true;
  o.box_lo = Eigen::Vector3d::Constant(-12);
  o.box_hi = Eigen::Vector3d::Constant(12);
  o.cell = 0.01;  // 2400³ cells
  try {
    build_dwwikp(r, 1, kLocked, Eigen::Matrix3d::Identity(), o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("memory cap"), std::string::npos) << e.what();
  }
  o = opt();
  o.memory_cap_bytes = 1000;  // the default box's grid cannot fit
  EXPECT_THROW(build_dwwikp(r, 1, kLocked, Eigen::Matrix3d::Identity(), o), InputError);
  o = opt();
  EXPECT_THROW(build_dwwikp(r, 1, 4.0, Eigen::Matrix3d::Identity(), o), InputError);  // > 180°
  o.samples = 1;
  EXPECT_THROW(build_dwwikp(r, 1, kLocked, Eigen::Matrix3d::Identity(), o), InputError);
}
