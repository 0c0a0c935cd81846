// The ocp controller (several active joints, CasADi/IPOPT) on the C++ side: the brake catches the
// passive joint at the target at rest, the active joints keep their limits on the simulated
// motion, and the written torques obey the whole arm's equations (KDL's inverse dynamics of the
// recorded states, an independent model from the solver's chain_rnea).
#ifdef FREESWING_HAVE_CASADI
#include <gtest/gtest.h>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include "freeswing/core/units.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/dynamics/ocp.hpp"
#include "freeswing/pipeline/adjustment.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::data;

class OcpGravity : public ::testing::TestWithParam<double> {};

TEST_P(OcpGravity, TwoJointsBrakeThePassiveOneAtTheTarget) {
  const Eigen::Vector3d grav(0, 0, -GetParam());
  const Robot r = Robot::from_file(data("robots/kuka_iiwa14.yaml"));
  // In orbit J4 fails; on the ground J1 (its axis vertical: gravity loads the moving and the
  // locked joints, not the free one, which a stand-still brake could then not catch).
  const int n = 7, k = GetParam() > 0 ? 0 : 3;
  Eigen::VectorXd q(n);
  q << 0.1, 0.5, 0.0, -1.2, 0.3, 0.6, 0.0;
  const MotionLimits L = motion_limits(r);
  SeveralJointsProblem p;
  p.robot = &r, p.failed = k, p.q = q, p.active = {1, 2}, p.gravity = grav;
  p.target = q(k) + 3 * kRadPerDeg;
  p.o.dt = 0.004;
  p.o.params = {{"intervals", 6}, {"substeps", 1}};
  p.friction = 0.05;
  p.max_velocity = L.velocity, p.max_acceleration = L.acceleration, p.max_torque = L.torque;
  const PassiveResult P = ocp_adjust(p);
  EXPECT_TRUE(P.settled);
  EXPECT_EQ(P.active_joints, (std::vector<int>{1, 2}));
  EXPECT_NEAR(P.passive_final, p.target, p.o.tol_q);
  const Series& S = P.series;
  ASSERT_EQ(S.Q.size(), S.t.size() * n);
  // Locked joints still; active ones within their limits; the passive torque is its friction
  // before the brake, and the active torques are KDL's inverse dynamics of the recorded motion
  // (accelerations by central differences of the recorded rates).
  KDL::ChainIdSolver_RNE rne(r.chain(), KDL::Vector(grav.x(), grav.y(), grav.z()));
  KDL::JntArray kq(n), kdq(n), kddq(n), ktau(n);
  KDL::Wrenches fext(r.chain().getNrOfSegments(), KDL::Wrench::Zero());
  double peak = 0, worst = 0;
  for (size_t i = 1; i + 1 < S.t.size(); ++i) {
    for (int j = 0; j < n; ++j)
      if (j != k && j != 1 && j != 2) EXPECT_EQ(S.Q[i * n + j], q(j));
    for (int j : {1, 2}) {
      EXPECT_LE(std::abs(S.dQ[i * n + j]), L.velocity(j) * (1 + 1e-6));
      EXPECT_TRUE(within_limits(r.joints()[j], S.Q[i * n + j]));
    }
    if (S.t[i + 1] > P.passive_settle_time - 0.02) continue;
    for (int j = 0; j < n; ++j) {
      kq(j) = S.Q[i * n + j], kdq(j) = S.dQ[i * n + j];
      kddq(j) = (S.dQ[(i + 1) * n + j] - S.dQ[(i - 1) * n + j]) / (S.t[i + 1] - S.t[i - 1]);
    }
    rne.CartToJnt(kq, kdq, kddq, fext, ktau);
    EXPECT_NEAR(S.Tau[i * n + k], -p.friction * S.dQ[i * n + k], 1e-12);
    for (int j : {1, 2}) peak = std::max(peak, std::abs(S.Tau[i * n + j])), worst = std::max(worst, std::abs(ktau(j) - S.Tau[i * n + j]));
  }
  EXPECT_GT(peak, 0);
  EXPECT_LE(worst, 0.05 * peak);
  std::printf("ocp: T = %.3f s, %d iterations, %.2f s CPU, %s; torque residual %.3g of peak %.3g N m\n", P.reference_duration,
              P.solver_iterations, P.solve_seconds, P.solver_status.c_str(), worst, peak);
}

// In orbit and under gravity (the passive joint then hangs: its link's weight acts on it too).
INSTANTIATE_TEST_SUITE_P(OrbitAndGround, OcpGravity, ::testing::Values(0.0, 9.81));
#endif
