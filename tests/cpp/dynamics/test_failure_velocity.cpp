// Velocities at failure (the brakes of the other joints conserve the two free joints' momenta),
// the quintic reference that starts moving, the active-joint limits, and the refusals that
// replace the old "simulation diverged" (pfl's centrifugal runaway; a passive joint nothing
// depends on).
#include <gtest/gtest.h>

#include "freeswing/core/units.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/dynamics/underactuated.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::deg;
using test::data;

namespace {


// A controller's refusal: in its result, not thrown (exceptions are for bad input only).
std::string message(const std::function<PassiveResult()>& f) {
  const PassiveResult r = f();
  EXPECT_FALSE(r.settled);
  return r.refusal;
}

}  // namespace

// Gauss's principle for an impulsive constraint: the velocity after the brakes minimizes the
// kinetic energy of the velocity jump, ½(v − dq)ᵀM(v − dq), over v with the braked joints at
// zero. Checked by perturbing the model's (dqa0, dqp0) in every direction.
TEST(FailureVelocity, BrakingKeepsTheFreeJointsMomentaGaussPrinciple) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = deg({115.6, 76, 45.6, 105.4, -76.4, -82.1, -176.1});
  const Eigen::VectorXd dq = deg({1.5, 4, -2, 3, 0.5, -1, 2});
  const Eigen::MatrixXd M = mass_matrix(r, q);
  for (int failed : {1, 3, 6}) {
    ReducedModel m(r, failed, q, ActiveSide::Front, Eigen::Vector3d::Zero(), dq);
    auto jump_energy = [&](double va, double vp) {
      Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
      v(m.active_joint()) = va;
      v(m.passive_joint()) = vp;
      return 0.5 * (v - dq).dot(M * (v - dq));
    };
    const double e0 = jump_energy(m.dqa0(), m.dqp0());
    for (int k = 0; k < 16; ++k) {
      const double a = 2 * M_PI * k / 16, h = 1e-4;
      EXPECT_GT(jump_energy(m.dqa0() + h * std::cos(a), m.dqp0() + h * std::sin(a)), e0) << failed;
    }
  }
  // Only the two free joints moving: the brakes do nothing.
  Eigen::VectorXd dq2 = Eigen::VectorXd::Zero(7);
  dq2(0) = 0.01, dq2(1) = -0.03;
  ReducedModel m2(r, 1, q, ActiveSide::Front, Eigen::Vector3d::Zero(), dq2);
  EXPECT_NEAR(m2.dqa0(), 0.01, 1e-12);
  EXPECT_NEAR(m2.dqp0(), -0.03, 1e-12);
  EXPECT_THROW(ReducedModel(r, 1, q, ActiveSide::Front, Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(3)),
               InputError);
}

// The quintic that starts with a velocity: boundary conditions, and its derivatives by central
// differences.
TEST(FailureVelocity, QuinticReferenceWithInitialVelocity) {
  const QuinticRef ref{0.2, 1.0, 10.0, 0.15};
  double q, dq, ddq;
  ref.eval(1e-12, q, dq, ddq);
  EXPECT_NEAR(q, 0.2, 1e-9);
  EXPECT_NEAR(dq, 0.15, 1e-9);
  EXPECT_NEAR(ddq, 0, 1e-9);
  ref.eval(10 - 1e-12, q, dq, ddq);
  EXPECT_NEAR(q, 1.0, 1e-9);
  EXPECT_NEAR(dq, 0, 1e-9);
  EXPECT_NEAR(ddq, 0, 1e-9);
  for (double t : {1.0, 3.3, 5.0, 8.7}) {
    const double h = 1e-5;
    double qp, dqp, ddqp, qm, dqm, ddqm;
    ref.eval(t, q, dq, ddq);
    ref.eval(t + h, qp, dqp, ddqp);
    ref.eval(t - h, qm, dqm, ddqm);
    EXPECT_NEAR(dq, (qp - qm) / (2 * h), 1e-8);
    EXPECT_NEAR(ddq, (dqp - dqm) / (2 * h), 1e-8);
  }
}

// A passive joint already moving, the active joint held still (target = where friction stops
// it): the exact exponential coast qp0 + M_pp q̇p0 / μ.
TEST(FailureVelocity, PassiveJointCoastsToMomentumOverFriction) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = deg({115.6, 76, 45.6, 105.4, -76.4, -82.1, -176.1});
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  dq(1) = 4 * kRadPerDeg;
  ReducedModel m(r, 1, q, ActiveSide::Front, Eigen::Vector3d::Zero(), dq);
  PassiveOptions o;
  o.dt = 2e-3;
  const double mu = friction_for(m, o);
  const double coast = q(1) + m.mass_matrix(q(0), q(1))(1, 1) * dq(1) / mu;
  EXPECT_NEAR(coast, q(1) + 5.0 * dq(1), 1e-12);  // default μ = M_pp / 5 s
  // The simulated run (RK4 until the brake), not the formula: J2 is caught at the coast angle.
  const PassiveResult res = adjust_passive(m, coast, o);
  EXPECT_TRUE(res.settled);
  EXPECT_NEAR(res.passive_final, coast, o.tol_q);
  EXPECT_NEAR(res.active_final, q(0), 1e-9);  // J1 held: the collocated PD keeps it exactly
  EXPECT_GT(res.passive_settle_time, 20.0);   // ~ 5 s · ln(4 / 0.005) ≈ 33 s of coasting
}

// J1 of a fixed-base arm in orbit: nothing depends on its angle, so J2 cannot move it; the
// refusal says where it comes to rest (angle + momentum / friction), and that target is accepted.
TEST(FailureVelocity, CyclicPassiveJointRefusedWithItsRestAngle) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = deg({116.56, 60, 44.65, 105.43, -76.51, -87.3, 168.68});
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  dq(0) = 1 * kRadPerDeg;
  ReducedModel m(r, 0, q, ActiveSide::Front, Eigen::Vector3d::Zero(), dq);
  ASSERT_TRUE(passive_is_cyclic(m));
  EXPECT_FALSE(passive_is_cyclic(ReducedModel(r, 1, q)));
  PassiveOptions o;
  o.dt = 2e-3;
  o.brake = "settled";  // rest to rest (braked in motion, J2 can shift it: test_active_joints.py)
  const double mu = friction_for(m, o);
  const Eigen::Matrix2d M = m.mass_matrix(m.qa0(), m.qp0());
  const double rest = q(0) + (M(1, 0) * m.dqa0() + M(1, 1) * m.dqp0()) / mu;
  EXPECT_NEAR(natural_rest_angle(m, mu), rest, 1e-12);
  const std::string e = message([&] { return adjust_passive(m, 90 * kRadPerDeg, o); });
  EXPECT_NE(e.find("comes to rest at"), std::string::npos) << e;
  const PassiveResult res = adjust_passive(m, rest, o);
  EXPECT_TRUE(res.settled);
  EXPECT_NEAR(res.passive_final, rest, 0.05 * kRadPerDeg);
}

// The old paper_j2 configuration: pfl used to report "simulation diverged at t = 11.25 s". The
// active joint's speed runs away (centrifugal torque against the reference); now it refuses
// and says so. pd-shooting refuses with the reachable range.
TEST(FailureVelocity, PflRunawayAndPdShootingRangeAreExplained) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  ReducedModel m(r, 1, deg({116.564965, 60, 44.653440, 105.429059, -76.508486, -87.304642, 168.683867}));
  PassiveOptions o;
  o.dt = 2e-3;
  o.controller = "pfl";
  std::string e = message([&] { return adjust_passive(m, 92 * kRadPerDeg, o); });
  EXPECT_NE(e.find("runs away"), std::string::npos) << e;
  EXPECT_NE(e.find("centrifugal"), std::string::npos) << e;
  o.controller = "pd-shooting";
  e = message([&] { return adjust_passive(m, 92 * kRadPerDeg, o); });
  EXPECT_NE(e.find("settles only within"), std::string::npos) << e;
}

// pd-shooting's set-points are kept within the active joint's position limits: with J1 limited
// to [100, 130] deg, a target that needs J1 at −62 deg is refused (naming the limits), and solved
// only when the limits are not enforced.
TEST(FailureVelocity, ActiveJointLimitsAreEnforced) {
  const Robot full = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  std::vector<Eigen::Isometry3d> after, body;
  std::vector<LinkInertia> links = full.links();
  std::vector<Joint> joints = full.joints();
  for (int i = 0; i < full.n(); ++i) after.push_back(full.after(i)), body.push_back(full.body(i));
  joints[0].lower = 100 * kRadPerDeg, joints[0].upper = 130 * kRadPerDeg;
  const Robot r("narrow_j1", full.base(), after, body, links, joints);
  ReducedModel m(r, 1, deg({115.3596, 80, 45.9182, 105.4563, -76.2171, -80.7579, -172.2697}));
  PassiveOptions o;
  o.dt = 2e-3;
  const std::string e = message([&] { return adjust_passive(m, 62 * kRadPerDeg, o); });
  EXPECT_NE(e.find("within its limits [100, 130] deg"), std::string::npos) << e;
  o.enforce_active_limits = false;
  const PassiveResult res = adjust_passive(m, 62 * kRadPerDeg, o);
  EXPECT_TRUE(res.settled);
  EXPECT_LT(res.qa_star, 100 * kRadPerDeg);  // only outside the limits
}
