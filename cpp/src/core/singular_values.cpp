#include "freeswing/core/singular_values.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace freeswing {

SmallVec singular_values(const SmallMat& A) {
  // Orthogonalize the shorter side's vectors: the columns of A if cols ≤ rows, else of Aᵀ.
  const bool tall = A.cols() <= A.rows();
  const int r = static_cast<int>(tall ? A.cols() : A.rows());  // vectors to orthogonalize
  const int len = static_cast<int>(tall ? A.rows() : A.cols());
  double V[12][12];  // V[j] = vector j (contiguous)
  for (int j = 0; j < r; ++j)
    for (int i = 0; i < len; ++i) V[j][i] = tall ? A(i, j) : A(j, i);

  // Pairs in round-robin order: each round's pairs are disjoint, so their rotations are
  // independent and the CPU overlaps their sqrt/divide latencies (the cost of a 6×6 SVD).
  int P[12 * 12 / 2][2], npairs = 0;
  {
    const int m = r + (r & 1);  // odd r: a dummy player m − 1 sits out each round
    int ring[13];
    for (int i = 0; i < m; ++i) ring[i] = i;
    for (int round = 0; round < m - 1; ++round) {
      for (int i = 0; i < m / 2; ++i) {
        const int a = ring[i], b = ring[m - 1 - i];
        if (a < r && b < r) {
          P[npairs][0] = std::min(a, b);
          P[npairs][1] = std::max(a, b);
          ++npairs;
        }
      }
      const int last = ring[m - 1];  // rotate all but ring[0]
      for (int i = m - 1; i > 1; --i) ring[i] = ring[i - 1];
      ring[1] = last;
    }
  }
  // Rotate while |a·b| > tol·|a||b| (LAPACK's dgesvj criterion): orthogonal to rounding.
  const double tol = len * std::numeric_limits<double>::epsilon(), tol2 = tol * tol;
  double nrm[12];  // squared norms, updated per rotation and refreshed every sweep
  for (int sweep = 0; sweep < 40; ++sweep) {
    for (int j = 0; j < r; ++j) {
      double n2 = 0;
      for (int i = 0; i < len; ++i) n2 += V[j][i] * V[j][i];
      nrm[j] = n2;
    }
    bool rotated = false;
    for (int k = 0; k < npairs; ++k) {
      const int p = P[k][0], q = P[k][1];
      double gamma = 0;
      for (int i = 0; i < len; ++i) gamma += V[p][i] * V[q][i];
      const double alpha = nrm[p], beta = nrm[q];
      if (!(gamma * gamma > tol2 * alpha * beta)) continue;
      rotated = true;
      // The rotation that zeroes the (p, q) entry of the 2×2 Gram block (Rutishauser's form);
      // it moves t·γ of squared norm from column p to column q.
      const double zeta = (beta - alpha) / (2 * gamma);
      const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1 + zeta * zeta));
      const double c = 1 / std::sqrt(1 + t * t), sn = c * t;
      for (int i = 0; i < len; ++i) {
        const double a = V[p][i], b = V[q][i];
        V[p][i] = c * a - sn * b;
        V[q][i] = sn * a + c * b;
      }
      nrm[p] = alpha - t * gamma;
      nrm[q] = beta + t * gamma;
    }
    if (!rotated) break;
  }
  SmallVec sv(r);
  for (int j = 0; j < r; ++j) {
    double n2 = 0;
    for (int i = 0; i < len; ++i) n2 += V[j][i] * V[j][i];
    sv(j) = std::sqrt(n2);
  }
  std::sort(sv.data(), sv.data() + r, std::greater<double>());
  return sv;
}

}  // namespace freeswing
