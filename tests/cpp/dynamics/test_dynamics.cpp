// Reduced (2-DOF) model against the full arm (KDL), conservation laws of the simulator, the two
// controllers on the reference arm, and the no-allocation property of the flight-style step.
#include <gtest/gtest.h>
#include <algorithm>
#include <kdl/chaindynparam.hpp>

#include "alloc_counter.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/dynamics/healthy_stage.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/dynamics/underactuated.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::data;

namespace {


struct Full {  // the full arm's M, C(q,q̇)q̇ and G straight from KDL
  Eigen::MatrixXd M;
  Eigen::VectorXd h, g;
};

Full full_dynamics(const Robot& r, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                   const Eigen::Vector3d& grav) {
  KDL::ChainDynParam dyn(r.chain(), KDL::Vector(grav.x(), grav.y(), grav.z()));
  KDL::JntArray a(r.n()), b(r.n()), c(r.n()), g(r.n());
  KDL::JntSpaceInertiaMatrix H(r.n());
  a.data = q;
  b.data = dq;
  dyn.JntToMass(a, H);
  dyn.JntToCoriolis(a, b, c);
  dyn.JntToGravity(a, g);
  return {H.data, c.data, g.data};
}

// The reduced model m of (passive, active) against the full arm's 2x2 block (M, h, gravity) at q
// and at `samples` - 1 random offsets of (qa, qp), with random speeds: its closed form and KDL
// on its 2-DOF chain alike.
void expect_full_block(const Robot& r, const ReducedModel& m, const Eigen::VectorXd& q, const Eigen::Vector3d& grav,
                       int samples, std::mt19937_64& gen, const std::string& where) {
  std::uniform_real_distribution<double> U(-1, 1);
  const int a = m.active_joint(), p = m.passive_joint();
  for (int s = 0; s < samples; ++s) {
    const double qa = q(a) + (s ? 2 * U(gen) : 0), qp = q(p) + (s ? 2 * U(gen) : 0);
    const double dqa = U(gen), dqp = U(gen);
    Eigen::VectorXd qf = q, dq = Eigen::VectorXd::Zero(r.n());
    qf(a) = qa, qf(p) = qp, dq(a) = dqa, dq(p) = dqp;
    const Full F = full_dynamics(r, qf, dq, grav);
    Eigen::Matrix2d Ms;
    Ms << F.M(a, a), F.M(a, p), F.M(p, a), F.M(p, p);
    const Eigen::Vector2d hs(F.h(a), F.h(p)), gs(F.g(a), F.g(p));
    const double tol = 1e-10 * (1 + Ms.cwiseAbs().maxCoeff());
    EXPECT_LT((m.mass_matrix(qa, qp) - Ms).cwiseAbs().maxCoeff(), tol) << where;
    EXPECT_LT((m.bias(qa, qp, dqa, dqp) - hs).cwiseAbs().maxCoeff(), tol) << where;
    EXPECT_LT((m.gravity_torque(qa, qp) - gs).cwiseAbs().maxCoeff(), 10 * tol) << where;
    EXPECT_LT((m.mass_matrix_kdl(qa, qp) - Ms).cwiseAbs().maxCoeff(), tol) << where;
    EXPECT_LT((m.bias_kdl(qa, qp, dqa, dqp) - hs).cwiseAbs().maxCoeff(), tol) << where;
    EXPECT_LT((m.gravity_torque_kdl(qa, qp) - gs).cwiseAbs().maxCoeff(), 10 * tol) << where;
  }
}

class BothArms : public ::testing::TestWithParam<std::string> {};

// The defining property (docs/method.md §4), for every failed joint: M is the full M's 2×2 submatrix and
// h the full h with the other joints still, at the locked configuration and away from it in
// (qa, qp); the closed form and KDL on the 2-DOF chain agree; gravity matches the full model's.
TEST_P(BothArms, ReducedModelIsTheFullModelWithOtherJointsLocked) {
  Robot r = Robot::from_file(data(GetParam()));
  std::mt19937_64 gen(11);
  const Eigen::Vector3d grav(0.3, -9.81, 1.2);
  for (int k = 0; k < r.n(); ++k) {
    for (int t = 0; t < 4; ++t) {
      Eigen::VectorXd q = test::random_q(r, gen);
      ReducedModel m(r, k, q, ActiveSide::Front, grav);
      const int a = m.active_joint(), p = m.passive_joint();
      EXPECT_EQ(p, k);
      EXPECT_EQ(a, k == 0 ? 1 : k - 1);
      expect_full_block(r, m, q, grav, 3, gen, "k=" + std::to_string(k));
    }
  }
}

// Any healthy joint as the active one (the bodies between it and the passive joint locked into
// one link): for every (passive, active) pair the model is still the full arm's 2x2 block, with
// the other joints still, the closed form and KDL on the 2-DOF chain alike; the fused links
// cover the arm once.
TEST_P(BothArms, AnyHealthyJointAsActiveIsTheFullModelWithOthersLocked) {
  Robot r = Robot::from_file(data(GetParam()));
  std::mt19937_64 gen(21);
  const Eigen::Vector3d grav(0.3, -9.81, 1.2);
  for (int k = 0; k < r.n(); ++k) {
    for (int a = 0; a < r.n(); ++a) {
      if (a == k) continue;
      Eigen::VectorXd q = test::random_q(r, gen);
      ReducedModel m(r, k, q, a, grav);
      ASSERT_EQ(m.active_joint(), a);
      ASSERT_EQ(m.passive_joint(), k);
      std::vector<int> links = m.active_links();
      links.insert(links.end(), m.passive_links().begin(), m.passive_links().end());
      std::sort(links.begin(), links.end());
      EXPECT_EQ(static_cast<int>(links.size()), r.n() - std::min(a, k));
      EXPECT_EQ(links.front(), std::min(a, k));
      expect_full_block(r, m, q, grav, 2, gen, "k=" + std::to_string(k) + " a=" + std::to_string(a));
    }
  }
  EXPECT_THROW(ReducedModel(r, 2, test::random_q(r, gen), 2), InputError);
  EXPECT_THROW(ReducedModel(r, 2, test::random_q(r, gen), r.n()), InputError);
}

// Fused links: masses add up, and the fused COM is the mass-weighted mean of the link COMs
// computed from the arm's own body frames.
TEST_P(BothArms, FusedMassAndComAreThoseOfTheFusedLinks) {
  Robot r = Robot::from_file(data(GetParam()));
  std::mt19937_64 gen(12);
  for (int k = 0; k < r.n(); ++k) {
    Eigen::VectorXd q = test::random_q(r, gen);
    ReducedModel m(r, k, q);
    Frame F[kMaxJoints + 1];
    joint_frames(r, q.data(), F);
    for (int which = 0; which < 2; ++which) {
      const auto& links = which ? m.passive_links() : m.active_links();
      const BodyInertia b = which ? m.passive_body_world() : m.active_body_world();
      double mass = 0;
      Eigen::Vector3d mc = Eigen::Vector3d::Zero();
      for (int i : links) {
        const Eigen::Matrix3d R = F[i].R * Eigen::AngleAxisd(q(i), Eigen::Vector3d::UnitZ()).toRotationMatrix();
        const Eigen::Vector3d c = F[i].p + R * (r.body(i) * r.links()[i].com);
        mass += r.links()[i].mass;
        mc += r.links()[i].mass * c;
      }
      EXPECT_NEAR(b.mass, mass, 1e-12 * mass);
      EXPECT_LT((b.com - mc / mass).norm(), 1e-10);
    }
    EXPECT_EQ(m.active_links().size() + m.passive_links().size(),
              static_cast<size_t>(r.n() - (k == 0 ? 0 : k - 1)));
  }
}

INSTANTIATE_TEST_SUITE_P(Dynamics, BothArms,
                         ::testing::Values("robots/ssrms_bupt.yaml", "robots/canadarm2.yaml"));

TEST(ReducedModel, PaperCasesPerpendicularParallelAndJ1) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = test::deg({114.46, 70, 46.85, 105.59, -75.09, -77.02, -160.61});
  ReducedModel j2(r, 1, q);  // J2 failed: J1 active, axes perpendicular (the paper's case 1)
  EXPECT_EQ(j2.active_joint(), 0);
  EXPECT_EQ(j2.axis_relation(), AxisRelation::Perpendicular);
  EXPECT_EQ(j2.passive_links().size(), 6u);
  EXPECT_NEAR(j2.passive_body().mass, 42.5 * 4 + 70 * 2, 1e-9);
  ReducedModel j4(r, 3, q);  // J4 failed: J3 active, axes parallel (case 2)
  EXPECT_EQ(j4.active_joint(), 2);
  EXPECT_EQ(j4.axis_relation(), AxisRelation::Parallel);
  ReducedModel j1(r, 0, q);  // J1 failed: J2 is the active joint, the passive one is proximal
  EXPECT_EQ(j1.active_joint(), 1);
  EXPECT_FALSE(j1.active_is_proximal());
  EXPECT_EQ(j1.active_links().size(), 6u);
  ReducedModel back(r, 1, q, ActiveSide::Back);
  EXPECT_EQ(back.active_joint(), 2);
  EXPECT_THROW(ReducedModel(r, 6, q, ActiveSide::Back), InputError);
  // Parallel axes: M_pp is the passive link's inertia about its axis, M_aa depends on qp.
  const Eigen::Matrix2d A = j4.mass_matrix(0, 0), B = j4.mass_matrix(0, 1.0);
  EXPECT_NEAR(A(1, 1), B(1, 1), 1e-9 * A(1, 1));
  EXPECT_GT(std::abs(A(0, 0) - B(0, 0)), 1.0);
}

// With μ = 0 and τ = 0 the kinetic energy is conserved (60 s at 1 ms).
TEST(Simulator, EnergyConservedWithoutFrictionOrTorque) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = test::deg({114.46, 70, 46.85, 105.59, -75.09, -77.02, -160.61});
  for (int k : {1, 3, 0}) {
    ReducedModel m(r, k, q);
    ReducedSim sim(m, 0.0, 1e-3);
    ReducedState x;
    x << m.qa0(), m.qp0(), 0.3, 0.5, 0, 0;
    const double E0 = sim.kinetic_energy(x);
    double worst = 0;
    for (int i = 0; i < 60000; ++i) {
      sim.step(x, 0.0, false);
      if (i % 100 == 0) worst = std::max(worst, std::abs(sim.kinetic_energy(x) - E0) / E0);
    }
    worst = std::max(worst, std::abs(sim.kinetic_energy(x) - E0) / E0);
    EXPECT_LE(worst, 1e-6) << "failed joint J" << k + 1;
    EXPECT_GT(std::abs(x(1) - m.qp0()), 1.0);  // it did move
  }
}

// With friction and a torque: ΔKE = ∫τ q̇a dt − ∫μ q̇p² dt.
TEST(Simulator, EnergyBalanceWithFrictionAndTorque) {
  Robot r = Robot::from_file(data("robots/canadarm2.yaml"));
  std::mt19937_64 gen(5);
  const Eigen::VectorXd q = test::random_q(r, gen);
  for (int k : {1, 3, 0}) {
    ReducedModel m(r, k, q);
    const double mu = 0.3 * m.mass_matrix(m.qa0(), m.qp0())(1, 1);
    ReducedSim sim(m, mu, 1e-3);
    ReducedState x;
    x << m.qa0(), m.qp0(), 0.0, 0.4, 0, 0;
    const double E0 = sim.kinetic_energy(x);
    for (int i = 0; i < 20000; ++i) {
      const double t = i * 1e-3;
      sim.step(x, 200.0 * std::sin(0.7 * t) * m.mass_matrix(0, 0)(0, 0) / 1000, false);
    }
    const double dKE = sim.kinetic_energy(x) - E0;
    const double scale = std::abs(x(4)) + std::abs(x(5));
    EXPECT_GT(x(5), 0.0);
    EXPECT_NEAR(dKE, x(4) - x(5), 1e-7 * scale) << "failed joint J" << k + 1;
  }
}

// The locked arm is the full arm with the locked joint's row and column removed.
TEST(LockedArm, MatchesFullModelWithJointRemoved) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  std::mt19937_64 gen(7);
  for (int k = 0; k < r.n(); ++k) {
    Eigen::VectorXd q = test::random_q(r, gen), dq = Eigen::VectorXd::Random(r.n());
    dq(k) = 0;
    LockedArm arm(r, k, q(k));
    const Full F = full_dynamics(r, q, dq, Eigen::Vector3d::Zero());
    VecJ qf(6), dqf(6), h, g;
    MatJ M;
    for (int i = 0; i < 6; ++i) qf(i) = q(arm.free_joints()[i]), dqf(i) = dq(arm.free_joints()[i]);
    arm.evaluate(qf.data(), dqf.data(), M, h, g);
    for (int i = 0; i < 6; ++i) {
      const int fi = arm.free_joints()[i];
      EXPECT_NEAR(h(i), F.h(fi), 1e-9 * (1 + F.h.cwiseAbs().maxCoeff()));
      for (int j = 0; j < 6; ++j)
        EXPECT_NEAR(M(i, j), F.M(fi, arm.free_joints()[j]), 1e-9 * F.M.cwiseAbs().maxCoeff());
    }
  }
}

// The paper scenario's J2 to 92°, two failure configurations: both controllers within 0.1°.
TEST(Controllers, BothSettleJ2OfTheReferenceArmAt92Degrees) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = test::deg({114.46, 60, 90, 0, -75.09, -77.02, -160.61});
  ReducedModel m(r, 1, q);
  for (const char* name : {"pd-shooting", "pfl"}) {
    PassiveOptions o;
    o.controller = name;
    o.dt = 2e-3;  // coarse keeps the test fast; the brake tolerance is what matters
    const PassiveResult res = adjust_passive(m, 92 * kRadPerDeg, o);
    EXPECT_TRUE(res.settled) << name;
    EXPECT_LT(std::abs(res.passive_final - 92 * kRadPerDeg), 0.1 * kRadPerDeg) << name;
    EXPECT_LT(std::abs(res.passive_error), 0.1 * kRadPerDeg) << name;
    EXPECT_GT(res.peak_torque, 0) << name;
    // The last recorded samples: both joints still.
    EXPECT_LT(std::abs(res.series.dqa.back()), 1e-3) << name;
  }
  PassiveOptions bad;
  bad.controller = "nope";
  EXPECT_THROW(adjust_passive(m, 92 * kRadPerDeg, bad), InputError);
}

// pd-shooting's set-point really is a root of the settling map (checked by an independent,
// finer simulation at half the step).
TEST(Controllers, PdShootingSetPointIsARootOfTheSettlingMap) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = test::deg({114.46, 70, 90, 0, -75.09, -77.02, -160.61});
  ReducedModel m(r, 1, q);
  PassiveOptions o;
  o.dt = 2e-3;
  const PassiveResult res = adjust_passive(m, 92 * kRadPerDeg, o);
  PassiveOptions fine = o;
  fine.dt = 1e-3;
  const double settle = settling_angle(m, res.qa_star, fine, res.friction);
  EXPECT_NEAR(settle, 92 * kRadPerDeg, 0.01 * kRadPerDeg);
}

// Stage 2: the healthy joints reach final_q; the locked joint does not move.
TEST(HealthyStage, ReachesFinalConfiguration) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  Eigen::VectorXd q0(7), qf(7);
  q0 << 111, 92, 90, 0, -75, -77, -160;
  qf << 114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61;
  q0 *= kRadPerDeg;
  qf *= kRadPerDeg;
  HealthyOptions o;
  o.gains.omega_n = 1.5;
  o.dt = 2e-3;
  const HealthyResult h = adjust_healthy(r, 1, 92 * kRadPerDeg, q0, qf, o);
  EXPECT_TRUE(h.settled);
  EXPECT_LT(h.final_error, 0.01 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(h.q_reached(1), 92 * kRadPerDeg);
  EXPECT_LT((fk(r, h.q_reached.data()).p - fk(r, qf.data()).p).norm(), 1e-3);
}

// Flight-style: one controller step + one integrator step allocate nothing.
TEST(FlightStyle, ControllerAndIntegratorStepsDoNotAllocate) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  const Eigen::VectorXd q = test::deg({114.46, 60, 90, 0, -75.09, -77.02, -160.61});
  ReducedModel m(r, 1, q, ActiveSide::Front, Eigen::Vector3d(0, 0, -9.81));
  ReducedSim sim(m, 5.0);
  PdActiveController pd{&m, PdGains{}, RampProfile::plan(q(0), 0, q(0) + 0.1, 0.07, 0.035), 5.0};
  PflController pfl{&m, PdGains{}, QuinticRef{q(1), 92 * kRadPerDeg, 30}, 5.0};
  ReducedState x;
  x << q(0), q(1), 0.01, 0.02, 0, 0;
  long n_alloc;
  {
    test::CountAllocs count;
    double c;
    for (int i = 0; i < 1000; ++i) {
      const double tau = (i % 2) ? pd.torque(x, i * 1e-3, i > 500) : pfl.torque(x, i * 1e-3, &c);
      sim.step(x, tau, i > 500);
    }
    n_alloc = count.count();
  }
  EXPECT_EQ(n_alloc, 0);
  // The counter works: a heap allocation inside a counting scope is seen.
  {
    test::CountAllocs count;
    auto* p = new std::vector<double>(100);
    delete p;
    EXPECT_GE(count.count(), 2);
  }
}

// The locked-arm step (KDL ChainDynParam with preallocated buffers) is allocation-free too.
TEST(FlightStyle, LockedArmStepDoesNotAllocate) {
  Robot r = Robot::from_file(data("robots/ssrms_bupt.yaml"));
  LockedArm arm(r, 1, 92 * kRadPerDeg);
  LockedArmSim sim(arm);
  ArmState x = ArmState::Zero(13);
  VecJ tau = VecJ::Constant(6, 10.0);
  sim.step(x, tau);  // warm-up
  long n_alloc;
  {
    test::CountAllocs count;
    for (int i = 0; i < 100; ++i) sim.step(x, tau);
    n_alloc = count.count();
  }
  EXPECT_EQ(n_alloc, 0);
}

}  // namespace
