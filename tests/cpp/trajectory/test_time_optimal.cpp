// The time-optimal law (TOPP-RA) against closed forms: one joint moving q = s is the bang-bang
// trapezoid (or triangle) of its limits; a joint along a circle-like path under a speed limit
// that varies with s is checked by its own constraints re-evaluated here at every grid point and
// by the bound of the speed limit alone (∫ ds / √x_max); and a path where a row does not depend on
// s̈ (a bound on ṡ alone) still starts and ends at rest.
#include <cmath>

#include <gtest/gtest.h>

#include "freeswing/trajectory/time_optimal.hpp"

using namespace freeswing;

namespace {

MotionLimits limits(int n, double v, double a) {
  MotionLimits L;
  L.velocity = Eigen::VectorXd::Constant(n, v);
  L.acceleration = Eigen::VectorXd::Constant(n, a);
  L.torque = Eigen::VectorXd::Zero(n);
  return L;
}

// joint 0: q = c·s (joint 1 is the "locked" one and ignored)
TimeLaw line_law(double length, double c, const MotionLimits& L, int N) {
  std::vector<double> s(N + 1);
  Eigen::MatrixXd q(2, N + 1), dq(2, N + 1), ddq = Eigen::MatrixXd::Zero(2, N + 1);
  for (int i = 0; i <= N; ++i) {
    s[i] = length * i / N;
    q.col(i) << c * s[i], 0.3;
    dq.col(i) << c, 0;
  }
  return time_optimal_law(joint_path_limits(s, q, dq, ddq, L, 1, nullptr));
}

}  // namespace

TEST(TimeOptimalLaw, OneJointIsTheTrapezoidOrTriangleOfItsLimits) {
  const MotionLimits L = limits(2, 0.5, 0.25);
  for (double len : {3.0, 0.4}) {        // cruise at v (len > v²/a = 1), or a triangle
    for (double c : {1.0, 2.0}) {        // q = c s: joint travel c·len
      const double V = c * len, v = 0.5, a = 0.25;
      const double exact = V > v * v / a ? V / v + v / a : 2 * std::sqrt(V / a);
      for (int N : {100, 1000}) {
        const TimeLaw T = line_law(len, c, L, N);
        ASSERT_TRUE(T.ok) << T.message;
        // N intervals: within a few grid steps of the exact switch
        EXPECT_NEAR(T.duration, exact, exact * 4.0 / N) << len << " " << c << " " << N;
        EXPECT_EQ(T.x.front(), 0.0);
        EXPECT_EQ(T.x.back(), 0.0);
        for (size_t i = 0; i < T.x.size(); ++i) EXPECT_LE(c * c * T.x[i], v * v * (1 + 1e-12));
        for (double u : T.u) EXPECT_LE(std::abs(c * u), a * (1 + 1e-9));
        // s(t) at the grid times is the grid
        double sv, sd, sa;
        for (size_t i = 0; i < T.t.size(); i += 37) {
          T.at(T.t[i], sv, sd, sa);
          EXPECT_NEAR(sv, T.s[i], 1e-9 * len);
          EXPECT_NEAR(sd, std::sqrt(T.x[i]), 1e-6);
        }
      }
    }
  }
}

TEST(TimeOptimalLaw, CurvedPathKeepsEveryRowAndBeatsNoBound) {
  // q0 = sin s, q1 = cos 2s: q' and q'' vary, so the speed limit moves with s and the
  // centripetal term q''·ṡ² takes part of the acceleration.
  const int N = 800;
  const double len = 3.0;
  MotionLimits L = limits(3, 1.0, 0.7);
  std::vector<double> s(N + 1);
  Eigen::MatrixXd q(3, N + 1), dq(3, N + 1), ddq(3, N + 1);
  for (int i = 0; i <= N; ++i) {
    const double x = s[i] = len * i / N;
    q.col(i) << std::sin(x), std::cos(2 * x), 0;
    dq.col(i) << std::cos(x), -2 * std::sin(2 * x), 0;
    ddq.col(i) << -std::sin(x), -4 * std::cos(2 * x), 0;
  }
  const TimeLaw T = time_optimal_law(joint_path_limits(s, q, dq, ddq, L, 2, nullptr));
  ASSERT_TRUE(T.ok) << T.message;
  double speed_bound = 0;  // time at the speed limit everywhere: no law is faster
  for (int i = 0; i < N; ++i) {
    const double xm0 = 1.0 / std::max(dq.col(i).head(2).cwiseAbs2().maxCoeff(), 1e-300);
    const double xm1 = 1.0 / std::max(dq.col(i + 1).head(2).cwiseAbs2().maxCoeff(), 1e-300);
    speed_bound += 2 * (s[i + 1] - s[i]) / (std::sqrt(xm0) + std::sqrt(xm1));
  }
  EXPECT_GT(T.duration, speed_bound);
  for (int i = 0; i <= N; ++i) {
    const double x = T.x[i];
    for (int j = 0; j < 2; ++j) {
      EXPECT_LE(dq(j, i) * dq(j, i) * x, 1.0 * (1 + 1e-9));
      // the acceleration at the point with the interval's s̈ that leaves it
      if (i < N) EXPECT_LE(std::abs(dq(j, i) * T.u[i] + ddq(j, i) * x), 0.7 * (1 + 1e-6)) << i << " " << j;
    }
  }
  // Slower limits: slower law, by exactly the time scale √(a ratio) when v scales by √ too.
  MotionLimits L4 = limits(3, 0.5, 0.175);
  const TimeLaw T4 = time_optimal_law(joint_path_limits(s, q, dq, ddq, L4, 2, nullptr));
  ASSERT_TRUE(T4.ok);
  EXPECT_NEAR(T4.duration, 2 * T.duration, 1e-6 * T.duration);
}

TEST(TimeOptimalLaw, ImpossibleRowIsRefusedNotIgnored) {
  // A row 0·u + 0·x within [1, 2]: no speed meets it (a gravity torque above its limit).
  PathLimits P;
  P.s = {0, 0.5, 1};
  P.x_max.assign(3, INFINITY);
  P.rows = 1;
  P.a = Eigen::MatrixXd::Zero(1, 3), P.b = Eigen::MatrixXd::Zero(1, 3);
  P.lo = Eigen::MatrixXd::Constant(1, 3, 1.0), P.hi = Eigen::MatrixXd::Constant(1, 3, 2.0);
  const TimeLaw T = time_optimal_law(P);
  EXPECT_FALSE(T.ok);
  EXPECT_NE(T.message.find("no feasible speed"), std::string::npos);
}

TEST(TimeOptimalLaw, SteepPathKeepsTheLimitAtBothEndsOfEveryInterval) {
  // One joint along q = e^{k s}: |q'| grows by e^{kΔ} across each interval (a joint near a
  // singularity of the Cartesian path). The joint moves monotonically, so the time-optimal law
  // is exactly the joint's own trapezoid over its travel e^{kL} − 1. The law's s̈ on an interval
  // must keep the acceleration limit at its end as well as at its start: at the start alone
  // (collocation) the end exceeds it by up to e^{kΔ} − 1, 8 % here.
  const int N = 100;
  const double len = 2.0, k = 4.0, v = 100.0, a = 1.0;  // a triangle: acceleration-bound
  const MotionLimits L = limits(2, v, a);
  std::vector<double> s(N + 1);
  Eigen::MatrixXd q(2, N + 1), dq(2, N + 1), ddq(2, N + 1);
  for (int i = 0; i <= N; ++i) {
    s[i] = len * i / N;
    const double e = std::exp(k * s[i]);
    q.col(i) << e, 0.3;
    dq.col(i) << k * e, 0;
    ddq.col(i) << k * k * e, 0;
  }
  const TimeLaw T = time_optimal_law(joint_path_limits(s, q, dq, ddq, L, 1, nullptr));
  ASSERT_TRUE(T.ok) << T.message;
  ASSERT_GT(std::exp(k * len / N) - 1, 0.08);
  for (int i = 0; i < N; ++i)
    for (int end : {i, i + 1}) {  // x at the interval's ends, the interval's s̈
      const double acc = dq(0, end) * T.u[i] + ddq(0, end) * T.x[end];
      EXPECT_LE(std::abs(acc), a * (1 + 1e-9)) << "interval " << i << ", point " << end;
    }
  const double V = q(0, N) - q(0, 0);
  const double exact = V > v * v / a ? V / v + v / a : 2 * std::sqrt(V / a);
  EXPECT_GE(T.duration, exact * (1 - 1e-9));
  EXPECT_LE(T.duration, exact * 1.05) << T.duration << " vs " << exact;
}
