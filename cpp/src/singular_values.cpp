#include "freeswing/singular_values.hpp"

#include <algorithm>
#include <cmath>

namespace freeswing {

SmallVec singular_values(const SmallMat& A_in) {
  // Work on the orientation with fewer columns: r = min(rows, cols) columns to orthogonalize.
  SmallMat A = A_in.cols() <= A_in.rows() ? A_in : SmallMat(A_in.transpose());
  const int m = static_cast<int>(A.rows()), r = static_cast<int>(A.cols());
  constexpr double tol = 1e-15;
  for (int sweep = 0; sweep < 60; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < r - 1; ++p) {
      for (int q = p + 1; q < r; ++q) {
        double alpha = 0, beta = 0, gamma = 0;
        for (int i = 0; i < m; ++i) {
          const double ap = A(i, p), aq = A(i, q);
          alpha += ap * ap;
          beta += aq * aq;
          gamma += ap * aq;
        }
        if (gamma == 0.0 || std::abs(gamma) <= tol * std::sqrt(alpha * beta)) continue;
        rotated = true;
        const double zeta = (beta - alpha) / (2.0 * gamma);
        const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1.0 + zeta * zeta));
        const double c = 1.0 / std::sqrt(1.0 + t * t), s = c * t;
        for (int i = 0; i < m; ++i) {
          const double ap = A(i, p), aq = A(i, q);
          A(i, p) = c * ap - s * aq;
          A(i, q) = s * ap + c * aq;
        }
      }
    }
    if (!rotated) break;
  }
  SmallVec sv(r);
  for (int j = 0; j < r; ++j) sv(j) = A.col(j).norm();
  std::sort(sv.data(), sv.data() + r, [](double a, double b) { return a > b; });
  return sv;
}

}  // namespace freeswing
