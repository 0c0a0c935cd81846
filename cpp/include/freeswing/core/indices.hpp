#pragma once
// Degraded kinematics performance indices (docs/method.md §2): the Jacobian with the locked joints'
// columns removed, its r = min(6, active columns) largest singular values σ1 ≥ … ≥ σr, and
//   manipulability      w = Π σi     (not sqrt(det JJᵀ): that underflows, and is 0 for r < 6)
//   condition number    κ = σ1 / σr  (+∞ when σr = 0)
//   min singular value  s = σr
// Optional characteristic length L > 0 scales the linear rows by 1/L (κ is unit-dependent).
#include <cstdint>

#include "freeswing/core/kinematics.hpp"

namespace freeswing {

struct DegradedIndices {
  double manipulability = 0.0;
  double condition_number = 0.0;
  double min_singular_value = 0.0;
};

// Bit i of the mask set = joint i (0-based) locked.
using JointMask = std::uint32_t;

DegradedIndices degraded_indices(const JacobianMat& J, JointMask locked, double char_length = 0.0);

// Convenience: indices at configuration q.
DegradedIndices degraded_indices(const Robot& robot, const double* q, JointMask locked,
                                 double char_length = 0.0);

}  // namespace freeswing
