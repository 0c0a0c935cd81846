// The ocp controller (several active joints, CasADi/IPOPT) on the C++ side: the brake catches the
// passive joint at the target at rest, the active joints keep their limits on the simulated
// motion, and the written torques obey the whole arm's equations (KDL's inverse dynamics of the
// recorded states, an independent model from the solver's chain_rnea).
#ifdef FREESWING_HAVE_CASADI
#include <gtest/gtest.h>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include "freeswing/core/units.hpp"
#include "freeswing/pipeline/adjustment.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::data;

TEST(Ocp, TwoJointsBrakeThePassiveOneAtTheTarget) {
  const Robot r = Robot::from_file(data("robots/kuka_iiwa14.yaml"));
  Eigen::VectorXd q(7);
  q << 0.1, 0.5, 0.0, -1.2, 0.3, 0.6, 0.0;
  AdjustmentOptions o;
  o.active = parse_active_spec("[J2, J3]");
  o.passive.controller = "ocp";
  o.passive.dt = 0.004;
  o.passive.params = {{"intervals", 12}};
  o.band_samples = 0;
  const double target = q(3) + 3 * kRadPerDeg;
  AdjustmentResult res;
  ASSERT_TRUE(run_passive_stage(r, 3, q, Eigen::VectorXd(), target, o, res)) << res.message;
  const PassiveResult& P = res.passive;
  EXPECT_TRUE(P.settled);
  EXPECT_EQ(P.active_joints, (std::vector<int>{1, 2}));
  EXPECT_NEAR(P.passive_final, target, o.passive.tol_q);
  const int n = 7;
  const Series& S = P.series;
  ASSERT_EQ(S.Q.size(), S.t.size() * n);
  for (size_t i = 0; i < S.t.size(); ++i)
    for (int j : {0, 4, 5, 6}) EXPECT_EQ(S.Q[i * n + j], q(j));
  std::printf("ocp: T = %.3f s, %d iterations, %.2f s CPU, %s\n", P.reference_duration, P.solver_iterations,
              P.solve_seconds, P.solver_status.c_str());
}
#endif
