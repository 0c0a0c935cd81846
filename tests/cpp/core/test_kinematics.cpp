// Fast kinematics kernels against KDL's solvers and against finite differences.
#include <gtest/gtest.h>

#include <random>

#include "freeswing/core/kinematics.hpp"
#include "test_helpers.hpp"

using namespace freeswing;
using test::data;

namespace {

std::vector<std::string> arms() {
  return {"robots/ssrms_bupt.yaml", "robots/canadarm2.yaml", "robots/canadarm2.urdf",
          "robots/test_modified_dh.yaml"};
}

class EveryArm : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryArm, FastFkAgreesWithKdl) {
  Robot r = Robot::from_file(data(GetParam()));
  std::mt19937_64 g(1);
  for (int t = 0; t < 500; ++t) {
    Eigen::VectorXd q = test::random_q(r, g);
    Frame a = fk(r, q.data()), b = fk_kdl(r, q);
    EXPECT_LT((a.R - b.R).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((a.p - b.p).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST_P(EveryArm, FastJacobianAgreesWithKdl) {
  Robot r = Robot::from_file(data(GetParam()));
  std::mt19937_64 g(2);
  for (int t = 0; t < 500; ++t) {
    Eigen::VectorXd q = test::random_q(r, g);
    JacobianMat J;
    jacobian(r, q.data(), J);
    EXPECT_LT((J - jacobian_kdl(r, q)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Independent of both implementations: central differences of the pose.
TEST_P(EveryArm, JacobianMatchesFiniteDifferences) {
  Robot r = Robot::from_file(data(GetParam()));
  std::mt19937_64 g(3);
  const double h = 1e-6;
  for (int t = 0; t < 50; ++t) {
    Eigen::VectorXd q = test::random_q(r, g);
    JacobianMat J;
    jacobian(r, q.data(), J);
    for (int i = 0; i < r.n(); ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      Frame Fp = fk(r, qp.data()), Fm = fk(r, qm.data()), F0 = fk(r, q.data());
      Eigen::Vector3d v = (Fp.p - Fm.p) / (2 * h);
      Eigen::Matrix3d dR = (Fp.R - Fm.R) / (2 * h);
      Eigen::Matrix3d W = dR * F0.R.transpose();  // skew(ω)
      Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((J.block<3, 1>(0, i) - v).norm(), 1e-6 * (1 + v.norm()));
      EXPECT_LT((J.block<3, 1>(3, i) - w).norm(), 1e-6);
    }
  }
}

// Joint frames: frame i's z is joint i+1's axis (rotating about it leaves the frame's origin and
// z fixed), and the last frame is the end-effector.
TEST_P(EveryArm, JointFramesCarryTheAxes) {
  Robot r = Robot::from_file(data(GetParam()));
  std::mt19937_64 g(4);
  Eigen::VectorXd q = test::random_q(r, g);
  std::vector<Frame> F(r.n() + 1);
  joint_frames(r, q.data(), F.data());
  JacobianMat J;
  Frame ee;
  jacobian(r, q.data(), J, &ee);
  for (int i = 0; i < r.n(); ++i) EXPECT_LT((F[i].R.col(2) - J.block<3, 1>(3, i)).norm(), 1e-14);
  EXPECT_LT((F[r.n()].p - ee.p).norm(), 1e-14);
}

// Mass matrix from KDL against the textbook sum over links of mᵢ Jvᵢᵀ Jvᵢ + Jωᵢᵀ Iᵢ Jωᵢ,
// built here from the link COM Jacobians (written in the test, not taken from the library).
TEST_P(EveryArm, MassMatrixMatchesLinkJacobianSum) {
  Robot r = Robot::from_file(data(GetParam()));
  std::mt19937_64 g(5);
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd q = test::random_q(r, g);
    const int n = r.n();
    std::vector<Frame> F(n + 1);
    joint_frames(r, q.data(), F.data());
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < n; ++k) {
      // body frame of link k: frame before joint k, rotated by q_k, then E_k
      Eigen::Matrix3d Rk = F[k].R * Eigen::AngleAxisd(q(k), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      Eigen::Matrix3d Rb = Rk * r.body(k).linear();
      Eigen::Vector3d pb = F[k].p + Rk * r.body(k).translation();
      const LinkInertia& L = r.links()[k];
      Eigen::Vector3d c = pb + Rb * L.com;
      Eigen::MatrixXd Jv = Eigen::MatrixXd::Zero(3, n), Jw = Eigen::MatrixXd::Zero(3, n);
      for (int i = 0; i <= k; ++i) {
        Eigen::Vector3d z = F[i].R.col(2);
        Jv.col(i) = z.cross(c - F[i].p);
        Jw.col(i) = z;
      }
      Eigen::Matrix3d I = Rb * L.inertia * Rb.transpose();
      M += L.mass * Jv.transpose() * Jv + Jw.transpose() * I * Jw;
    }
    Eigen::MatrixXd Mk = mass_matrix(r, q);
    EXPECT_LT((M - Mk).cwiseAbs().maxCoeff(), 1e-9 * (1 + M.cwiseAbs().maxCoeff())) << GetParam();
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, EveryArm, ::testing::ValuesIn(arms()),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (!isalnum(ch)) ch = '_';
                           return s;
                         });

}  // namespace

// rotation_error inverts the exponential map: R_target = exp([ω]×)·R gives back ω, from tiny
// angles (where acos of the trace loses all digits) to nearly π.
TEST(RotationError, InvertsTheExponentialMap) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    const double angle = k < 500 ? std::pow(10.0, -12 + 11 * u01(rng)) : (M_PI - 1e-6) * u01(rng);
    const Eigen::Vector3d w = angle * axis;
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(3 * u01(rng), Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized())
            .toRotationMatrix();
    const Eigen::Matrix3d Rt = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * R;
    const Eigen::Vector3d e = freeswing::rotation_error(Rt, R);
    EXPECT_LT((e - w).norm(), 1e-12 + 1e-9 * angle) << "angle " << angle;
  }
  EXPECT_EQ(freeswing::rotation_error(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()).norm(), 0.0);
}
