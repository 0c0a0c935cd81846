// A joint trajectory is `ok` only when every limit holds on its samples: speed and acceleration
// by finite differences recomputed here from the positions alone, torque by KDL's recursive
// Newton–Euler on the locked chain.
#include <algorithm>

#include <gtest/gtest.h>

#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include "freeswing/core/units.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/ik/locked_arm.hpp"
#include "freeswing/trajectory/trajectory.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {

struct Ratios {
  double v = 0, a = 0, tau = 0;
};

Ratios check(const Robot& r, int locked, const Trajectory& T, const MotionLimits& L, const Eigen::Vector3d& g) {
  Ratios out;
  LockedArm arm(r, locked, T.q[0](locked));
  KDL::ChainIdSolver_RNE rne(arm.chain(), KDL::Vector(g.x(), g.y(), g.z()));
  const int d = arm.dof();
  const size_t N = T.t.size();
  // What a controller interpolating the samples commands: each interval's speed, and the
  // accelerations from rest over the first interval and to rest over the last.
  for (size_t m = 0; m + 1 < N; ++m)
    out.v = std::max(out.v, ((T.q[m + 1] - T.q[m]) / (T.t[m + 1] - T.t[m])).cwiseQuotient(L.velocity).cwiseAbs().maxCoeff());
  if (N >= 2) {
    const double h0 = T.t[1] - T.t[0], h1 = T.t[N - 1] - T.t[N - 2];
    out.a = std::max(out.a, (2.0 * (T.q[1] - T.q[0]) / (h0 * h0)).cwiseQuotient(L.acceleration).cwiseAbs().maxCoeff());
    out.a = std::max(out.a, (2.0 * (T.q[N - 2] - T.q[N - 1]) / (h1 * h1)).cwiseQuotient(L.acceleration).cwiseAbs().maxCoeff());
  }
  for (size_t m = 1; m + 1 < N; ++m) {
    const double h1 = T.t[m] - T.t[m - 1], h2 = T.t[m + 1] - T.t[m];
    const Eigen::VectorXd v = (T.q[m + 1] - T.q[m - 1]) / (h1 + h2);
    const Eigen::VectorXd a = 2.0 * ((T.q[m + 1] - T.q[m]) / h2 - (T.q[m] - T.q[m - 1]) / h1) / (h1 + h2);
    out.v = std::max(out.v, v.cwiseQuotient(L.velocity).cwiseAbs().maxCoeff());
    out.a = std::max(out.a, a.cwiseQuotient(L.acceleration).cwiseAbs().maxCoeff());
    KDL::JntArray q(d), qd(d), qdd(d), tau(d);
    KDL::Wrenches f(arm.chain().getNrOfSegments(), KDL::Wrench::Zero());
    for (int c = 0; c < d; ++c) {
      const int j = arm.free_joints()[c];
      q(c) = T.q[m](j), qd(c) = v(j), qdd(c) = a(j);
    }
    rne.CartToJnt(q, qd, qdd, f, tau);
    for (int c = 0; c < d; ++c) {
      const int j = arm.free_joints()[c];
      if (L.has_torque(j)) out.tau = std::max(out.tau, std::abs(tau(c)) / L.torque(j));
    }
  }
  return out;
}

double polyline_distance(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& w) {
  double best = INFINITY;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    const Eigen::Vector3d u = w[i + 1] - w[i];
    const double t = std::clamp((p - w[i]).dot(u) / u.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (w[i] + t * u)).norm());
  }
  return best;
}

}  // namespace

TEST(TrajectoryLimits, OkMeansSpeedAndAccelerationHoldByFiniteDifferences) {
  const Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  Eigen::VectorXd q(7);
  q << 114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61;
  q *= kRadPerDeg;
  const Frame F = fk(r, q.data());
  const std::vector<Eigen::Vector3d> wp{F.p, F.p + Eigen::Vector3d(0.6, -0.4, 0.3), F.p + Eigen::Vector3d(1.2, 0.2, 0.1)};
  for (double vcap : {double(NAN), 1.0}) {  // the file's limits, then a scenario's 1°/s on every joint
    TrajectoryOptions o;
    o.dt = 0.05;
    o.limits = motion_limits(r, std::isnan(vcap) ? LimitOverrides{} : LimitOverrides{{vcap * kRadPerDeg}, {}});
    const Trajectory T = joint_trajectory(r, 1, q, wp, F.R, o);
    ASSERT_TRUE(T.ok) << T.message;
    const Ratios x = check(r, 1, T, o.limits, Eigen::Vector3d::Zero());
    EXPECT_LE(x.v, 1 + 1e-6);
    EXPECT_LE(x.a, 1 + 1e-6);
    EXPECT_NEAR(x.v, T.max_velocity_ratio, 1e-9);
    EXPECT_NEAR(x.a, T.max_acceleration_ratio, 1e-9);
    // The samples lie on the path (Newton); midway between them, the chord of one step.
    double on = 0;
    for (size_t m = 0; m < T.t.size(); ++m) on = std::max(on, polyline_distance(fk(r, T.q[m].data()).p, wp));
    EXPECT_LT(on, 1e-6);
    EXPECT_LE(on, T.max_path_error);
    EXPECT_LT(T.max_path_error, o.path_tolerance);
  }
}

// Canadarm2 from its URDF: speed and effort from the file, acceleration the default (v_max / 2 s),
// and torque under a weak gravity (lunar gravity alone would take joints above their 2332 N·m:
// that is refused, naming one): the trajectory slows down until the torque holds, by recursive
// Newton–Euler of the samples (the time law limits the torque at every dense point).
TEST(TrajectoryLimits, UrdfDefaultsAndTorqueUnderGravity) {
  const Robot r = Robot::from_file(test::data("robots/canadarm2.urdf"));
  Eigen::VectorXd q(7);
  q << -23, -29.8, 20, -58.8, 24.7, 21.3, 20.5;
  q *= kRadPerDeg;
  const Frame F = fk(r, q.data());
  const std::vector<Eigen::Vector3d> wp{F.p, F.p + Eigen::Vector3d(0.0, 0.8, 0.4)};
  TrajectoryOptions o;
  o.dt = 0.1;
  o.gravity = Eigen::Vector3d(0, 0, -1.62);
  o.limits = motion_limits(r);
  const Trajectory moon = joint_trajectory(r, 2, q, wp, F.R, o);
  EXPECT_FALSE(moon.ok);
  {  // it names a joint that gravity alone takes above its limit: KDL's Newton–Euler at rest here
    LockedArm arm(r, 2, q(2));
    KDL::ChainIdSolver_RNE rne(arm.chain(), KDL::Vector(0, 0, -1.62));
    const int d = arm.dof();
    KDL::JntArray qk(d), z(d), tau(d);
    KDL::Wrenches f(arm.chain().getNrOfSegments(), KDL::Wrench::Zero());
    for (int c = 0; c < d; ++c) qk(c) = q(arm.free_joints()[c]);
    rne.CartToJnt(qk, z, z, f, tau);
    const size_t at = moon.message.find("holding J");
    ASSERT_NE(at, std::string::npos) << moon.message;
    EXPECT_NE(moon.message.find("against gravity"), std::string::npos) << moon.message;
    const int named = std::stoi(moon.message.substr(at + 9)) - 1;
    int c = 0;
    while (c < d && arm.free_joints()[c] != named) ++c;
    ASSERT_LT(c, d) << moon.message;
    EXPECT_GT(std::abs(tau(c)), 2332.0) << moon.message;
  }
  const Eigen::Vector3d g(0, 0, -0.3);
  o.dt = 0.1;
  o.gravity = g;
  o.limits = motion_limits(r);
  for (int i = 0; i < 7; ++i) ASSERT_EQ(o.limits.acceleration_source[i], "default");
  const Trajectory T = joint_trajectory(r, 2, q, wp, F.R, o);
  ASSERT_TRUE(T.ok) << T.message << " " << T.max_velocity_ratio << " " << T.max_acceleration_ratio << " " << T.max_torque_ratio;
  const Ratios x = check(r, 2, T, o.limits, g);
  EXPECT_LE(x.v, 1 + 1e-6);
  EXPECT_LE(x.a, 1 + 1e-6);
  EXPECT_LE(x.tau, 1 + 1e-6);
  // Halve every torque limit above the gravity load: the same path takes longer, within them.
  MotionLimits tight = o.limits;
  for (int i = 0; i < 7; ++i) tight.torque(i) = std::max(1.0, 0.6 * T.peak_torque(i));
  o.limits = tight;
  const Trajectory T2 = joint_trajectory(r, 2, q, wp, F.R, o);
  if (T2.ok) {
    EXPECT_GT(T2.duration, T.duration);
    EXPECT_LE(check(r, 2, T2, tight, g).tau, 1 + 1e-6);
  } else {  // gravity alone above a limit: refused, and it says so
    EXPECT_NE(T2.message.find("gravity"), std::string::npos) << T2.message;
  }
}
