#pragma once
// Singular values of a small dense matrix (rows, cols ≤ kMaxJoints, min(rows, cols) ≤ 6) by
// one-sided (Hestenes) Jacobi: rotate pairs of columns until they are mutually orthogonal; the
// singular values are then the column norms. Works on the matrix itself, not on the Gram matrix
// JᵀJ (which would square κ and lose σ_min below √ε·σ_max), so small singular values keep
// their accuracy for κ up to ~1e12. Fixed-capacity storage: allocates nothing. About 5× faster
// than Eigen::JacobiSVD on the 6×6 degraded Jacobian, where it is the hot kernel of the DWWIKP.
#include <Eigen/Dense>

#include "freeswing/robot.hpp"

namespace freeswing {

using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;

// Writes the r = min(rows, cols) singular values of A, in decreasing order, to s; returns r.
int small_singular_values(const SmallMat& A, double* s);

}  // namespace freeswing
