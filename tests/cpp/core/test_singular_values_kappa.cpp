// The one-sided Jacobi singular values on matrices with prescribed singular values up to
// κ = 1e12, and the degraded indices of the reference arm against Eigen::JacobiSVD.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "freeswing/core/indices.hpp"
#include "freeswing/core/singular_values.hpp"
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

TEST(SingularValuesKappa, PrescribedSingularValuesUpToKappa1e12) {
  std::mt19937_64 g(12);
  for (double kappa : {1.0, 10.0, 1e4, 1e8, 1e12}) {
    for (int t = 0; t < 100; ++t) {
      Eigen::VectorXd sigma(6);
      // Geometric spread from 20 down to 20/κ, so κ is exact.
      for (int i = 0; i < 6; ++i) sigma(i) = 20.0 * std::pow(kappa, -i / 5.0);
      Eigen::MatrixXd M = random_orthogonal(6, g) * sigma.asDiagonal() * random_orthogonal(6, g).transpose();
      SmallMat A = M;
      const SmallVec s = singular_values(A);
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(s(i), sigma(i), 1e-14 * 20 * 8) << "kappa " << kappa;
      // The small singular value keeps relative accuracy ~ ε·κ, like any backward-stable SVD.
      EXPECT_NEAR(s(0) / s(5), kappa, kappa * std::max(1e-12, 1e-15 * kappa * 10)) << kappa;
    }
  }
}

// degraded_indices on the reference arm against JacobiSVD of the degraded Jacobian.
TEST(SingularValuesKappa, DegradedIndicesOnTheReferenceArm) {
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
