// Joint limits (file, scenario, default), short-way joint differences, and the motion profiles,
// each against an independent reference: brute force over the 2π-equivalents, finite
// differences of densely sampled positions, and the closed forms of the rest-to-rest profiles.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "freeswing/core/units.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/core/motion_profile.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {

// Second differences of x(t) sampled every h: speed and acceleration by central differences.
struct Fd {
  double max_v = 0, max_a = 0, max_v_late = 0;
};
template <class F>
Fd finite_differences(F&& x_of_t, double T, double h, double late_from) {
  Fd f;
  for (double t = h; t + h <= T + 1e-12; t += h) {
    const double xm = x_of_t(t - h), x0 = x_of_t(t), xp = x_of_t(t + h);
    const double v = (xp - xm) / (2 * h), a = (xp - 2 * x0 + xm) / (h * h);
    f.max_v = std::max(f.max_v, std::abs(v));
    f.max_a = std::max(f.max_a, std::abs(a));
    if (t >= late_from) f.max_v_late = std::max(f.max_v_late, std::abs(v));
  }
  return f;
}
}  // namespace

TEST(JointDelta, ShortestEquivalentWithinLimitsByBruteForce) {
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 5000; ++trial) {
    const double lo = -M_PI * (0.5 + 1.0 * std::abs(U(g))), hi = M_PI * (0.5 + 1.0 * std::abs(U(g)));
    const double from = lo + (hi - lo) * 0.5 * (1 + U(g));
    const double to = 4 * M_PI * U(g);
    // Brute force: every 2π-equivalent of `to` in [lo, hi], the one nearest `from`.
    double best = NAN;
    for (int m = -6; m <= 6; ++m) {
      const double c = to + 2 * M_PI * m;
      if (c < lo - 1e-9 || c > hi + 1e-9) continue;
      if (std::isnan(best) || std::abs(c - from) < std::abs(best)) best = c - from;
    }
    const double d = joint_delta(from, to, lo, hi);
    if (std::isnan(best)) {
      EXPECT_DOUBLE_EQ(d, to - from);
    } else {
      EXPECT_NEAR(std::abs(d), std::abs(best), 1e-12) << from << " " << to << " [" << lo << ", " << hi << "]";
      EXPECT_NEAR(std::remainder(from + d - to, 2 * M_PI), 0, 1e-9);
      EXPECT_GE(from + d, lo - 1e-9);
      EXPECT_LE(from + d, hi + 1e-9);
    }
  }
  // ±180° limits: 170° → −170° cannot cross the stop, so it goes the long way round.
  EXPECT_NEAR(joint_delta(170 * kRadPerDeg, -170 * kRadPerDeg, -M_PI, M_PI), -340 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(joint_delta(170 * kRadPerDeg, -170 * kRadPerDeg, -M_PI, 1.5 * M_PI), 20 * kRadPerDeg, 1e-12);
}

TEST(MotionLimits, FileScenarioAndDefault) {
  const Robot bupt = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  MotionLimits L = motion_limits(bupt);
  EXPECT_NEAR(L.velocity(0), 4 * kRadPerDeg, 1e-15);
  EXPECT_NEAR(L.acceleration(0), 2 * kRadPerDeg, 1e-15);
  EXPECT_EQ(L.velocity_source[0], "file");
  EXPECT_FALSE(L.has_torque(0));
  // A scenario can only tighten what the file gives.
  L = motion_limits(bupt, {{10 * kRadPerDeg}, {1 * kRadPerDeg}});
  EXPECT_NEAR(L.velocity(3), 4 * kRadPerDeg, 1e-15);
  EXPECT_EQ(L.velocity_source[3], "file");
  EXPECT_NEAR(L.acceleration(3), 1 * kRadPerDeg, 1e-15);
  EXPECT_EQ(L.acceleration_source[3], "scenario");
  // URDF: speed and effort, never acceleration → the default v_max / 2 s.
  const Robot urdf = Robot::from_file(test::data("robots/canadarm2.urdf"));
  L = motion_limits(urdf);
  for (int i = 0; i < urdf.n(); ++i) {
    EXPECT_EQ(L.acceleration_source[i], "default");
    EXPECT_NEAR(L.acceleration(i), L.velocity(i) / kDefaultRampTime, 1e-15);
    EXPECT_NEAR(L.torque(i), urdf.joints()[i].max_torque, 0);
    EXPECT_GT(L.torque(i), 0);
  }
  // Per joint, and bad counts.
  std::vector<double> per(urdf.n(), 0.5 * kRadPerDeg);
  L = motion_limits(urdf, {{}, per});
  EXPECT_EQ(L.acceleration_source[2], "scenario");
  EXPECT_THROW(motion_limits(urdf, {{1.0, 2.0}, {}}), InputError);
  EXPECT_THROW(motion_limits(urdf, {{-1.0}, {}}), InputError);
}

TEST(RampProfile, MeetsItsLimitsByFiniteDifferencesAndEndsAtRest) {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const double vmax = 0.05 + 0.2 * std::abs(U(g)), amax = 0.02 + 0.1 * std::abs(U(g));
    const double x0 = U(g), x1 = x0 + 2 * U(g);
    const double v0 = (trial % 3 == 0) ? 1.5 * vmax * U(g) : 0.8 * vmax * U(g);  // some over the limit
    const RampProfile p = RampProfile::plan(x0, v0, x1, vmax, amax);
    double x, v, a;
    p.at(p.duration(), x, v, a);
    EXPECT_NEAR(x, x1, 1e-10);
    EXPECT_EQ(v, 0.0);
    p.at(0, x, v, a);
    EXPECT_NEAR(x, x0, 1e-15);
    EXPECT_NEAR(v, v0, 1e-15);
    auto pos = [&](double t) { double xx, vv, aa; p.at(t, xx, vv, aa); return xx; };
    const double h = std::max(1e-4, p.duration() / 20000);
    // Once any initial overspeed is braked (at most |v0|/a_max), speed stays within v_max.
    const Fd f = finite_differences(pos, p.duration(), h, std::abs(v0) / amax + 2 * h);
    EXPECT_LE(f.max_a, amax * (1 + 1e-6) + 1e-9) << trial;
    EXPECT_LE(f.max_v_late, vmax * (1 + 1e-6)) << trial;
    // The reported speed is the derivative of the reported position.
    for (double t : {0.1 * p.duration(), 0.5 * p.duration(), 0.9 * p.duration()}) {
      double xx, vv, aa;
      p.at(t, xx, vv, aa);
      EXPECT_NEAR(vv, (pos(t + 1e-6) - pos(t - 1e-6)) / 2e-6, 1e-6);
    }
  }
  // Closed forms of the rest-to-rest profile: triangle T = 2√(D/a), trapezoid T = D/v + v/a.
  EXPECT_NEAR(RampProfile::plan(0, 0, 0.01, 1.0, 0.5).duration(), 2 * std::sqrt(0.01 / 0.5), 1e-12);
  EXPECT_NEAR(RampProfile::plan(0, 0, 3.0, 0.5, 0.25).duration(), 3.0 / 0.5 + 0.5 / 0.25, 1e-12);
  EXPECT_NEAR(RampProfile::plan(1, 0, -2.0, 0.5, 0.25).duration(), 3.0 / 0.5 + 0.5 / 0.25, 1e-12);
}

TEST(SyncedMove, EveryJointWithinItsLimitsTogetherAlongAStraightLine) {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 6;
    Eigen::VectorXd q0(n), d(n), v(n), a(n);
    for (int i = 0; i < n; ++i) {
      q0(i) = U(g), d(i) = 2 * U(g), v(i) = 0.05 + 0.1 * std::abs(U(g)), a(i) = 0.02 + 0.05 * std::abs(U(g));
    }
    if (trial % 5 == 0) d(trial % n) = 0;
    const SyncedMove m(q0, d, v, a);
    const double T = m.duration(), h = T / 4000;
    double worst_v = 0, worst_a = 0;
    for (int i = 0; i < n; ++i) {
      auto qi = [&](double t) { Eigen::VectorXd q, dq, ddq; m.at(t, q, dq, ddq); return q(i); };
      const Fd f = finite_differences(qi, T, h, 0);
      EXPECT_LE(f.max_v, v(i) * (1 + 1e-6));
      EXPECT_LE(f.max_a, a(i) * (1 + 1e-4) + 1e-12);
      worst_v = std::max(worst_v, f.max_v / v(i));
      worst_a = std::max(worst_a, f.max_a / a(i));
    }
    // The slowest joint sets the pace: some joint reaches one of its limits.
    EXPECT_GT(std::max(worst_v, worst_a), 0.99);
    Eigen::VectorXd q, dq, ddq;
    m.at(T, q, dq, ddq);
    EXPECT_LT((q - (q0 + d)).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_EQ(dq.cwiseAbs().maxCoeff(), 0.0);
    m.at(0.37 * T, q, dq, ddq);  // on the straight line q0 + s·Δ
    const double s = d.dot(q - q0) / d.squaredNorm();
    EXPECT_LT((q - q0 - s * d).cwiseAbs().maxCoeff(), 1e-12);
  }
}
