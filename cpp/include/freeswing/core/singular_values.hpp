#pragma once
// Singular values of a small dense matrix (at most 12 × 12) by one-sided Jacobi (Hestenes):
// orthogonalize the columns by plane rotations; the singular values are the column norms.
// It has high relative accuracy (Demmel & Veselić 1992) — small σ of an ill-conditioned
// Jacobian (κ up to ~1e8 on the reference arm) come out as accurately as with JacobiSVD — and
// it is ~3× faster than Eigen's JacobiSVD at 6 × 6 (bench/bench_svd): pairs are visited in
// round-robin order so that consecutive rotations are independent and their latencies overlap.
#include <Eigen/Dense>

namespace freeswing {

using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1>;

// The min(rows, cols) singular values of A, descending.
SmallVec singular_values(const SmallMat& A);

}  // namespace freeswing
