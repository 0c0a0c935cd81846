// The adjustment's commanded motions against the arm's limits, checked independently of what the
// stages report about themselves: finite differences of the recorded positions, KDL's own FK for
// the end-effector excursion, KDL's recursive Newton–Euler for the torque, and a brute-force
// shortest-way difference for the healthy-joint motion.
#include <gtest/gtest.h>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include "freeswing/core/units.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/dynamics/healthy_stage.hpp"
#include "freeswing/ik/locked_arm.hpp"
#include "freeswing/lock_angle/lock_angle_study.hpp"
#include "freeswing/pipeline/adjustment.hpp"
#include "freeswing/pipeline/scenario.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::deg;

namespace {

// Largest |central difference| ratios of a series (rows t, columns joints) to per-joint limits,
// the differences taken `stride` samples apart (steps may differ: the last sample comes when the
// motion has settled).
void fd_ratios(const std::vector<double>& t, const std::vector<Eigen::VectorXd>& q, int stride,
               const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax, double& rv, double& ra) {
  rv = ra = 0;
  for (size_t m = stride; m + stride < t.size(); ++m) {
    const double h1 = t[m] - t[m - stride], h2 = t[m + stride] - t[m];
    const Eigen::VectorXd v = (q[m + stride] - q[m - stride]) / (h1 + h2);
    const Eigen::VectorXd a = 2.0 * ((q[m + stride] - q[m]) / h2 - (q[m] - q[m - stride]) / h1) / (h1 + h2);
    rv = std::max(rv, v.cwiseQuotient(vmax).cwiseAbs().maxCoeff());
    ra = std::max(ra, a.cwiseQuotient(amax).cwiseAbs().maxCoeff());
  }
}

Robot with_joint_limits(const Robot& full, int j, double lo, double hi, double torque = -1) {
  std::vector<Eigen::Isometry3d> after, body;
  for (int i = 0; i < full.n(); ++i) after.push_back(full.after(i)), body.push_back(full.body(i));
  std::vector<Joint> joints = full.joints();
  joints[j].lower = lo, joints[j].upper = hi;
  if (torque >= 0) joints[j].max_torque = torque;
  return Robot(full.name() + "_modified", full.base(), after, body, full.links(), joints);
}

}  // namespace

// The healthy-joint stage on the reference arm: the recorded joint series stays within every
// joint's speed and acceleration limits (finite differences), the motion goes the short way, and
// the reported excursion is KDL's FK of the recorded configurations.
TEST(FlyableHealthyStage, WithinLimitsShortWayAndExcursionByKdlFk) {
  const Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q0 = deg({128.4, 94, 45.64, 105.43, -76.43, -82.05, 176.11});
  const Eigen::VectorXd qf = deg({114.29, 94, 47.02, 105.62, -74.84, -76.43, -158.66});
  HealthyOptions o;
  o.dt = 2e-3;
  o.record_dt = 0.02;
  o.limits = motion_limits(r);
  const Eigen::Vector3d p_ref = fk(r, qf.data()).p;
  o.excursion_from = p_ref;
  const HealthyResult h = adjust_healthy(r, 1, 94 * kRadPerDeg, q0, qf, o);
  ASSERT_TRUE(h.settled);
  // Each joint the short way among the 2π-equivalents of its target within its limits (brute
  // force): J7 176.11° → −158.66° cannot take the 25° across the ±180° stop (201.34° is outside
  // the limits), so it turns back 334.77°.
  for (int i = 0; i < r.n(); ++i) {
    double best = NAN;
    for (int m = -2; m <= 2; ++m) {
      const double c = qf(i) + 2 * M_PI * m;
      if (c < r.joints()[i].lower - 1e-9 || c > r.joints()[i].upper + 1e-9) continue;
      if (std::isnan(best) || std::abs(c - q0(i)) < std::abs(best)) best = c - q0(i);
    }
    EXPECT_NEAR(h.motion(i), i == 1 ? 0.0 : best, 1e-9) << "J" << i + 1;
  }
  const int n = r.n();
  std::vector<Eigen::VectorXd> Q;
  for (size_t m = 0; m < h.t.size(); ++m) Q.emplace_back(Eigen::Map<const Eigen::VectorXd>(h.Q.data() + m * n, n));
  double rv, ra;
  fd_ratios(h.t, Q, 5, o.limits.velocity, o.limits.acceleration, rv, ra);
  EXPECT_LE(rv, 1.0);
  EXPECT_LE(ra, 1.0 + 1e-3);
  EXPECT_GT(std::max(rv, ra), 0.95);  // and it uses them (not a needlessly slow motion)
  // Excursion: KDL's FK of every recorded configuration.
  KDL::ChainFkSolverPos_recursive fks(r.chain());
  double ex = 0;
  for (size_t m = 0; m < Q.size(); ++m) {
    KDL::JntArray jq(n);
    jq.data = Q[m];
    KDL::Frame F;
    fks.JntToCart(jq, F);
    const double e = (Eigen::Vector3d(F.p.x(), F.p.y(), F.p.z()) - p_ref).norm();
    EXPECT_NEAR(h.excursion[m], e, 1e-9);
    ex = std::max(ex, e);
  }
  EXPECT_NEAR(h.max_ee_excursion, ex, 0.01 * ex + 1e-3);  // the stage also sees between samples
  EXPECT_GE(h.max_ee_excursion, ex - 1e-12);
}

// Torque limits (Canadarm2's 2332 N·m): the stage slows down until the inverse-dynamics torque
// of the recorded motion — KDL's recursive Newton–Euler on the locked chain, from finite
// differences of the positions — stays within them.
TEST(FlyableHealthyStage, TorqueLimitsHoldByRecursiveNewtonEuler) {
  const Robot full = Robot::from_file(test::data("robots/canadarm2.yaml"));
  // A tight limit on J1 so that it binds at the default speed and acceleration.
  const Robot r = with_joint_limits(full, 0, full.joints()[0].lower, full.joints()[0].upper, 300.0);
  const Eigen::VectorXd q0 = deg({-23, -29.8, 20, -58.8, 24.7, 21.3, 20.5});
  Eigen::VectorXd qf = q0;
  qf(0) += 25 * kRadPerDeg, qf(3) -= 10 * kRadPerDeg, qf(5) += 15 * kRadPerDeg;
  HealthyOptions o;
  o.dt = 2e-3;
  o.record_dt = 0.02;
  o.limits = motion_limits(r);
  const HealthyResult h = adjust_healthy(r, 2, q0(2), q0, qf, o);
  ASSERT_TRUE(h.settled);
  EXPECT_GE(h.slowdowns, 1);
  EXPECT_LE(h.peak_torque_ratio, 1.0);
  LockedArm arm(r, 2, q0(2));
  KDL::ChainIdSolver_RNE rne(arm.chain(), KDL::Vector::Zero());
  const int d = arm.dof(), n = r.n(), s = 2;
  double worst = 0;
  for (size_t m = s; m + s < h.t.size(); ++m) {
    const double h1 = h.t[m] - h.t[m - s], h2 = h.t[m + s] - h.t[m];
    KDL::JntArray q(d), qd(d), qdd(d), tau(d);
    KDL::Wrenches f(arm.chain().getNrOfSegments(), KDL::Wrench::Zero());
    for (int c = 0; c < d; ++c) {
      const int j = arm.free_joints()[c];
      const double a = h.Q[(m - s) * n + j], b = h.Q[m * n + j], e = h.Q[(m + s) * n + j];
      q(c) = b, qd(c) = (e - a) / (h1 + h2), qdd(c) = 2 * ((e - b) / h2 - (b - a) / h1) / (h1 + h2);
    }
    ASSERT_GE(rne.CartToJnt(q, qd, qdd, f, tau), 0);
    for (int c = 0; c < d; ++c) {
      const int j = arm.free_joints()[c];
      if (o.limits.has_torque(j)) worst = std::max(worst, std::abs(tau(c)) / o.limits.torque(j));
    }
  }
  EXPECT_LE(worst, 1.02);  // finite differences of 20 ms samples against a 2 ms controller
  EXPECT_GT(worst, 0.8);
}

// The passive stage: the active joint's recorded series within its limits by finite differences
// (the paper scenario's state at failure, J2 swinging at 4°/s).
TEST(FlyablePassiveStage, ActiveJointWithinItsLimitsByFiniteDifferences) {
  const Scenario s = load_scenario(test::data("scenarios/paper_j2.yaml"));
  const Robot r = Robot::from_file(s.robot_path);
  ReducedModel m(r, 1, s.q_at_failure, ActiveSide::Front, Eigen::Vector3d::Zero(), s.dq_at_failure);
  PassiveOptions o;
  o.dt = 2e-3;
  const PassiveResult res = adjust_passive(m, 97 * kRadPerDeg, o);
  ASSERT_TRUE(res.settled);
  std::vector<Eigen::VectorXd> qa;
  for (double x : res.series.qa) qa.push_back(Eigen::VectorXd::Constant(1, x));
  double rv, ra;
  fd_ratios(res.series.t, qa, 5, Eigen::VectorXd::Constant(1, 4 * kRadPerDeg), Eigen::VectorXd::Constant(1, 2 * kRadPerDeg), rv, ra);
  EXPECT_LE(rv, 1.0);
  EXPECT_LE(ra, 1.0 + 1e-3);
  EXPECT_GT(ra, 0.9);
  EXPECT_NEAR(res.peak_active_speed, rv * 4 * kRadPerDeg, 0.01 * 4 * kRadPerDeg);
}

// A swing that reaches the passive joint's limit stop: J2 limited to [70, 80]° and coasting up
// at 4°/s from 76° hits 80°; the stop holds it there (inelastic), the series never passes it, and
// the result reports the contact.
TEST(FlyablePassiveStage, LimitStopIsModelledAndReported) {
  const Scenario s = load_scenario(test::data("scenarios/paper_j2.yaml"));
  const Robot r = with_joint_limits(Robot::from_file(s.robot_path), 1, 70 * kRadPerDeg, 80 * kRadPerDeg);
  ReducedModel m(r, 1, s.q_at_failure, ActiveSide::Front, Eigen::Vector3d::Zero(), s.dq_at_failure);
  PassiveOptions o;
  o.dt = 2e-3;
  const PassiveResult res = adjust_passive(m, 80 * kRadPerDeg, o);
  EXPECT_TRUE(res.settled);
  EXPECT_GE(res.stop_hits, 1);
  EXPECT_NEAR(res.stop_angle, 80 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(res.first_stop_time, 1.0, 0.2);  // 4° at 4°/s, slowing under friction
  for (double qp : res.series.qp) EXPECT_LE(qp, 80 * kRadPerDeg + 1e-12);
  // Without the stop model the joint swings past its limit (what the stop prevents).
  o.passive_stops = false;
  bool left = false;
  EXPECT_GT(settling_angle(m, m.qa0(), o, friction_for(m, o), &left), 80 * kRadPerDeg);
}

// The study never picks an angle outside the failed joint's limits.
TEST(FlyablePassiveStage, LockAngleStudyStaysWithinThePassiveJointsLimits) {
  const Robot full = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  const Robot r = with_joint_limits(full, 1, 70 * kRadPerDeg, 100 * kRadPerDeg);
  const Eigen::VectorXd q = deg({115.62, 76, 45.64, 105.43, -76.43, -82.05, -176.11});
  LockAngleOptions o;
  o.step = 2 * kRadPerDeg;
  o.samples = 3000;
  o.seeds = 1;
  o.cell = 1.0;
  const LockAngleResult res = lock_angle_study(r, 1, fk(r, q.data()), q, o);
  ASSERT_TRUE(res.ok);
  for (double a : res.angles) {
    EXPECT_GE(a, 70 * kRadPerDeg - 1e-12);
    EXPECT_LE(a, 100 * kRadPerDeg + 1e-12);
  }
  EXPECT_GE(res.best_angle, 70 * kRadPerDeg - 1e-12);
  EXPECT_LE(res.best_angle, 100 * kRadPerDeg + 1e-12);
}

// One adjustment: with a bound on the excursion below what the motion needs, the result is
// infeasible and says so.
TEST(FlyableAdjustment, ExcursionBoundMakesItInfeasible) {
  const Scenario s = load_scenario(test::data("scenarios/paper_j2.yaml"));
  const Robot r = Robot::from_file(s.robot_path);
  AdjustmentOptions o;
  o.passive.dt = 2e-3;
  const Eigen::VectorXd fq = deg({114.29, 94, 47.02, 105.62, -74.84, -76.43, -158.66});
  AdjustmentResult a = adjust(r, 1, s.q_at_failure, s.dq_at_failure, 94 * kRadPerDeg, &fq, o);
  ASSERT_EQ(a.status, 0) << a.message;
  EXPECT_LT(a.ee_position_error, 1e-3);
  o.max_ee_excursion = 0.5 * a.healthy.max_ee_excursion;
  a = adjust(r, 1, s.q_at_failure, s.dq_at_failure, 94 * kRadPerDeg, &fq, o);
  EXPECT_EQ(a.status, 3);
  EXPECT_NE(a.message.find("max_ee_excursion_m"), std::string::npos) << a.message;
}
