// The one-sided Jacobi kernel against Eigen's JacobiSVD, including ill-conditioned matrices.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "freeswing/core/singular_values.hpp"

using namespace freeswing;

TEST(SingularValues, MatchJacobiSvdOnRandomShapes) {
  std::mt19937_64 g(7);
  std::normal_distribution<double> N(0, 1);
  for (int t = 0; t < 2000; ++t) {
    const int rows = 1 + t % 7, cols = 1 + (t / 7) % 8;
    SmallMat A(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) A(i, j) = N(g);
    SmallVec s = singular_values(A);
    Eigen::VectorXd e = Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(A)).singularValues();
    ASSERT_EQ(s.size(), e.size());
    for (int i = 0; i < s.size(); ++i) EXPECT_NEAR(s(i), e(i), 1e-12 * (1 + e(0)));
  }
}

// Graded matrices U·diag(σ)·Vᵀ with σ down to 1e-9: the small σ keep their relative accuracy.
TEST(SingularValues, IllConditionedKeepRelativeAccuracy) {
  std::mt19937_64 g(8);
  std::normal_distribution<double> N(0, 1);
  for (int t = 0; t < 200; ++t) {
    Eigen::MatrixXd X(6, 6), Y(6, 6);
    for (int i = 0; i < 36; ++i) X(i) = N(g), Y(i) = N(g);
    Eigen::MatrixXd U = Eigen::HouseholderQR<Eigen::MatrixXd>(X).householderQ();
    Eigen::MatrixXd V = Eigen::HouseholderQR<Eigen::MatrixXd>(Y).householderQ();
    Eigen::VectorXd sig(6);
    sig << 30, 5, 1, 0.1, 1e-4, 3e-8;
    SmallMat A = U * sig.asDiagonal() * V.transpose();
    SmallVec s = singular_values(A);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(s(i) / sig(i), 1.0, 1e-6) << i;
  }
}

TEST(SingularValues, RankDeficientGivesZero) {
  SmallMat A = SmallMat::Zero(6, 6);
  A(0, 0) = 2;
  A(1, 1) = 1;
  SmallVec s = singular_values(A);
  EXPECT_DOUBLE_EQ(s(0), 2);
  EXPECT_DOUBLE_EQ(s(1), 1);
  EXPECT_EQ(s(5), 0.0);
}
