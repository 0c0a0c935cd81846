// The one-sided Jacobi singular values against Eigen::JacobiSVD and against matrices built
// with prescribed singular values (U·diag(σ)·Vᵀ), up to κ = 1e12.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "freeswing/indices.hpp"
#include "freeswing/small_svd.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {

Eigen::MatrixXd random_orthogonal(int n, std::mt19937_64& g) {
  std::normal_distribution<double> N;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = N(g);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
}

}  // namespace

TEST(SmallSvd, AgreesWithJacobiSvdOnRandomShapes) {
  std::mt19937_64 g(11);
  std::normal_distribution<double> N;
  for (auto [rows, cols] : {std::pair{6, 6}, {6, 5}, {6, 7}, {6, 4}, {6, 1}, {3, 6}, {6, 12}}) {
    for (int t = 0; t < 200; ++t) {
      SmallMat A(rows, cols);
      for (int i = 0; i < A.size(); ++i) A.data()[i] = 5 * N(g);
      double s[kMaxJoints];
      const int r = small_singular_values(A, s);
      ASSERT_EQ(r, std::min(rows, cols));
      Eigen::JacobiSVD<Eigen::MatrixXd> ref{Eigen::MatrixXd(A)};
      for (int i = 0; i < r; ++i)
        EXPECT_NEAR(s[i], ref.singularValues()(i), 1e-13 * ref.singularValues()(0));
    }
  }
}

TEST(SmallSvd, PrescribedSingularValuesUpToKappa1e12) {
  std::mt19937_64 g(12);
  for (double kappa : {1.0, 10.0, 1e4, 1e8, 1e12}) {
    for (int t = 0; t < 100; ++t) {
      Eigen::VectorXd sigma(6);
      // Geometric spread from 20 down to 20/κ, so κ is exact.
      for (int i = 0; i < 6; ++i) sigma(i) = 20.0 * std::pow(kappa, -i / 5.0);
      Eigen::MatrixXd M = random_orthogonal(6, g) * sigma.asDiagonal() * random_orthogonal(6, g).transpose();
      SmallMat A = M;
      double s[kMaxJoints];
      small_singular_values(A, s);
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(s[i], sigma(i), 1e-14 * 20 * 8) << "kappa " << kappa;
      // The small singular value keeps relative accuracy ~ ε·κ, like any backward-stable SVD.
      EXPECT_NEAR(s[0] / s[5], kappa, kappa * std::max(1e-12, 1e-15 * kappa * 10)) << kappa;
    }
  }
}

TEST(SmallSvd, ExactRankDeficiencyAndZeroColumns) {
  std::mt19937_64 g(13);
  Eigen::VectorXd sigma(6);
  sigma << 9, 4, 2, 1, 0.5, 0;
  Eigen::MatrixXd M = random_orthogonal(6, g) * sigma.asDiagonal() * random_orthogonal(6, g).transpose();
  double s[kMaxJoints];
  small_singular_values(SmallMat(M), s);
  EXPECT_LT(s[5], 1e-14 * 9);
  SmallMat Z = SmallMat::Zero(6, 6);
  Z(0, 0) = 3;
  small_singular_values(Z, s);
  EXPECT_DOUBLE_EQ(s[0], 3);
  for (int i = 1; i < 6; ++i) EXPECT_EQ(s[i], 0);
}

// degraded_indices on the reference arm against JacobiSVD of the degraded Jacobian.
TEST(SmallSvd, DegradedIndicesOnTheReferenceArm) {
  Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  std::mt19937_64 g(14);
  for (int t = 0; t < 2000; ++t) {
    Eigen::VectorXd q = test::random_q(r, g);
    JacobianMat J;
    jacobian(r, q.data(), J);
    const DegradedIndices d = degraded_indices(J, 1u << 1);
    Eigen::MatrixXd Jf(6, 6);
    for (int i = 0, c = 0; i < 7; ++i)
      if (i != 1) Jf.col(c++) = J.col(i);
    Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(Jf).singularValues();
    EXPECT_NEAR(d.manipulability, sv.prod(), 1e-12 * std::max(1.0, sv.prod()));
    EXPECT_NEAR(d.min_singular_value, sv(5), 1e-13 * sv(0));
    const double kref = sv(0) / sv(5);
    EXPECT_NEAR(d.condition_number, kref, kref * kref * 1e-14 + 1e-12 * kref);
  }
}
