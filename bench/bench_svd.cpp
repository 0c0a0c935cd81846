// Degraded-index kernel: one-sided Jacobi (singular_values, used by degraded_indices)
// against Eigen::JacobiSVD on the reference arm's 6×6 degraded Jacobians (J2 locked), one thread.
#include <Eigen/SVD>
#include <chrono>
#include <cstdio>
#include <random>

#include "freeswing/core/indices.hpp"
#include "freeswing/core/singular_values.hpp"

using namespace freeswing;

int main() {
  Robot r = Robot::from_file(std::string(FREESWING_DATA_DIR) + "/robots/ssrms_bupt.yaml");
  const int N = 200000;
  std::mt19937_64 g(1);
  std::vector<SmallMat> Js(N);
  for (auto& A : Js) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q(i) = std::uniform_real_distribution<double>(-M_PI, M_PI)(g);
    q(1) = 92 * M_PI / 180;
    JacobianMat J;
    jacobian(r, q.data(), J);
    A.resize(6, 6);
    for (int i = 0, c = 0; i < 7; ++i)
      if (i != 1) A.col(c++) = J.col(i);
  }
  using clk = std::chrono::steady_clock;
  double sink = 0;
  auto t0 = clk::now();
  for (const auto& A : Js) {
    Eigen::JacobiSVD<SmallMat> svd(A);
    sink += svd.singularValues()(5);
  }
  auto t1 = clk::now();
  for (const auto& A : Js) {
    sink -= singular_values(A)(5);
  }
  auto t2 = clk::now();
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd q(7);
    q.setConstant(0.1 * (k % 17));
    JacobianMat J;
    jacobian(r, q.data(), J);
    sink += J(0, 0);
  }
  auto t3 = clk::now();
  const double a = std::chrono::duration<double>(t1 - t0).count();
  const double b = std::chrono::duration<double>(t2 - t1).count();
  const double c = std::chrono::duration<double>(t3 - t2).count();
  std::printf("6x6 singular values, %d matrices, 1 thread\n", N);
  std::printf("  Eigen::JacobiSVD      %.3f s  (%.2f us each)\n", a, 1e6 * a / N);
  std::printf("  one-sided Jacobi      %.3f s  (%.2f us each)  speed-up %.2fx\n", b, 1e6 * b / N, a / b);
  std::printf("  (jacobian for scale   %.3f s  (%.2f us each))\n", c, 1e6 * c / N);
  std::printf("  checksum %.3e\n", sink);
}
