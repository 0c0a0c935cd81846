// The general 6R's eigenvalue kernel (ik_eigenvalues.cpp: Hessenberg + Francis double-shift QR
// on the active window) against Eigen's EigenSolver on the same matrices: random dense 24×24
// matrices, and companion matrices of 12×12 quadratic matrix polynomials built to have the
// general 6R's spurious factor (1 + x²)⁴ (a fourfold ±i) and near-double real roots.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <complex>
#include <random>
#include <vector>

#include "ik/ik_internal.hpp"

using Mat24 = Eigen::Matrix<double, 24, 24>;

namespace {

// The largest distance from an eigenvalue of one set to its nearest unused one in the other,
// relative to 1 + |λ| (a greedy matching: the sets are small and the test sets well separated).
double set_distance(std::vector<std::complex<double>> a, std::vector<std::complex<double>> b) {
  double worst = 0;
  for (const auto& x : a) {
    size_t best = 0;
    for (size_t j = 1; j < b.size(); ++j)
      if (std::abs(b[j] - x) < std::abs(b[best] - x)) best = j;
    worst = std::max(worst, std::abs(b[best] - x) / (1 + std::abs(x)));
    b.erase(b.begin() + static_cast<long>(best));
  }
  return worst;
}

std::vector<std::complex<double>> ours(const Mat24& C) {
  std::complex<double> ev[24];
  EXPECT_TRUE(freeswing::ik::companion_eigenvalues(C, ev));
  return {ev, ev + 24};
}

std::vector<std::complex<double>> eigens(const Mat24& C) {
  const Eigen::EigenSolver<Mat24> es(C, false);
  EXPECT_EQ(es.info(), Eigen::Success);
  std::vector<std::complex<double>> v;
  for (int i = 0; i < 24; ++i) v.push_back(es.eigenvalues()(i));
  return v;
}

}  // namespace

TEST(CompanionEigenvalues, RandomMatricesAgreeWithEigen) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0, 1);
  for (int t = 0; t < 200; ++t) {
    Mat24 C;
    for (int i = 0; i < 24; ++i)
      for (int j = 0; j < 24; ++j) C(i, j) = g(rng) * (t % 3 == 0 ? 1e3 : 1.0);
    EXPECT_LT(set_distance(ours(C), eigens(C)), 1e-9) << "matrix " << t;
  }
}

TEST(CompanionEigenvalues, SpuriousFactorAndNearDoubleRootsAgreeWithEigen) {
  // Σ(x) = (U diag(d_k(x)) V) with d_k quadratics: four (1 + x²), real pairs (x − r)(x − r − δ)
  // with δ down to 1e-6, and complex pairs; the companion of Σ2⁻¹Σ(x) has those roots.
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int t = 0; t < 100; ++t) {
    Eigen::Matrix<double, 12, 12> U, V;
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j) U(i, j) = g(rng), V(i, j) = g(rng);
    Eigen::Matrix<double, 12, 12> S0 = Eigen::Matrix<double, 12, 12>::Zero(), S1 = S0, S2 = S0;
    std::vector<std::complex<double>> roots;
    for (int k = 0; k < 12; ++k) {
      double c0, c1;  // d_k(x) = x² + c1 x + c0
      if (k < 4) {
        c0 = 1, c1 = 0;
        roots.push_back({0, 1}), roots.push_back({0, -1});
      } else if (k < 9) {
        const double r = u(rng), d = std::pow(10.0, -1 - (t + k) % 6);
        c0 = r * (r + d), c1 = -(2 * r + d);
        roots.push_back(r), roots.push_back(r + d);
      } else {
        const double re = u(rng), im = 0.1 + std::abs(u(rng));
        c0 = re * re + im * im, c1 = -2 * re;
        roots.push_back({re, im}), roots.push_back({re, -im});
      }
      S0(k, k) = c0, S1(k, k) = c1, S2(k, k) = 1;
    }
    S0 = U * S0 * V, S1 = U * S1 * V, S2 = U * S2 * V;
    Mat24 C = Mat24::Zero();
    C.topRightCorner<12, 12>().setIdentity();
    const Eigen::PartialPivLU<Eigen::Matrix<double, 12, 12>> lu(S2);
    C.bottomLeftCorner<12, 12>() = -lu.solve(S0);
    C.bottomRightCorner<12, 12>() = -lu.solve(S1);
    const auto a = ours(C), b = eigens(C);
    // a fourfold ±i is located only to ~eps^(1/4) by any backward-stable method; a 1e-6 pair
    // to ~eps/1e-6: both methods against the roots built in, and against each other
    EXPECT_LT(set_distance(a, roots), 1e-3) << "case " << t;
    EXPECT_LT(set_distance(b, roots), 1e-3) << "case " << t;
    EXPECT_LT(set_distance(a, b), 2e-3) << "case " << t;
  }
}
