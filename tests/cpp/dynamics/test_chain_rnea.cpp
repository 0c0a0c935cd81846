// The templated Newton-Euler of the ocp controller (chain_rnea.hpp), in double, against KDL's full
// model: M column by column (unit accelerations, no velocity, no gravity), h (velocities only) and
// g, on the reference arms and the URDF canadarm2, in orbit and under gravity.
#include <gtest/gtest.h>
#include <kdl/chaindynparam.hpp>
#include <random>

#include "freeswing/core/robot.hpp"
#include "freeswing/dynamics/chain_rnea.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::data;

class RneaArms : public ::testing::TestWithParam<std::string> {};

TEST_P(RneaArms, MatchesKdlFullModel) {
  const Robot r = Robot::from_file(data("robots/" + GetParam()));
  const int n = r.n();
  const Eigen::Vector3d grav(0.3, -1.2, -9.81);
  const ChainRneaData d0 = chain_rnea_data(r), dg = chain_rnea_data(r, grav);
  KDL::ChainDynParam dyn(r.chain(), KDL::Vector(grav.x(), grav.y(), grav.z()));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> q(n), dq(n), zero(n, 0.0);
    for (int i = 0; i < n; ++i) q[i] = U(rng), dq[i] = 0.4 * U(rng);
    KDL::JntArray a(n), b(n), c(n), g(n);
    KDL::JntSpaceInertiaMatrix H(n);
    for (int i = 0; i < n; ++i) a(i) = q[i], b(i) = dq[i];
    dyn.JntToMass(a, H);
    dyn.JntToCoriolis(a, b, c);
    dyn.JntToGravity(a, g);
    const double scale = H.data.cwiseAbs().maxCoeff();
    for (int j = 0; j < n; ++j) {
      std::vector<double> e(n, 0.0);
      e[j] = 1;
      const std::vector<double> col = chain_rnea<double>(d0, q, zero, e);
      for (int i = 0; i < n; ++i) EXPECT_NEAR(col[i], H(i, j), 1e-9 * scale) << GetParam() << " M(" << i << "," << j << ")";
    }
    const std::vector<double> h = chain_rnea<double>(d0, q, dq, zero);
    const std::vector<double> gg = chain_rnea<double>(dg, q, zero, zero);
    const double hs = std::max(1.0, c.data.cwiseAbs().maxCoeff()), gs = std::max(1.0, g.data.cwiseAbs().maxCoeff());
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(h[i], c(i), 1e-9 * hs) << GetParam() << " h(" << i << ")";
      EXPECT_NEAR(gg[i], g(i), 1e-9 * gs) << GetParam() << " g(" << i << ")";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, RneaArms,
                         ::testing::Values("ssrms_bupt.yaml", "canadarm2.urdf", "kuka_iiwa14.yaml", "test_modified_dh.yaml"),
                         [](const auto& i) {
                           std::string s = i.param;
                           for (char& ch : s) if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return s;
                         });
