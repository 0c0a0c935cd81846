#pragma once
// A provable necessary condition for a pose to be reachable by a 6-joint chain
// T(u) = A0·Rz(u1)·A1·…·Rz(u6)·A6: the origin o1 = A0·0 lies on axis 1 and the point
// W = T·A6⁻¹·0 on axis 6, so |W − o1| = |(A1·Rz(u2)·…·A5)·0| depends on u2..u5 alone. Its range
// over the limits is bounded once per chain; a pose whose |W − o1| falls outside has no
// solution, whatever its attitude (the fixed-attitude map rejects such cells before the solve).
#include "freeswing/ik/ik.hpp"

namespace freeswing {

struct WristDistanceBounds {
  double lo = 0, hi = 0;       // lo ≤ |W − o1| ≤ hi for every u2..u5 within the limits
  Eigen::Vector3d o1, w_tip;   // o1 in the base; W in the tip frame (W = T.p + T.R·w_tip)
  int boxes = 0;               // boxes the branch and bound evaluated
  // False when no solution of the chain can reach a pose with this position of W.
  bool admits(const Frame& T) const {
    const double d = (T.p + T.R * w_tip - o1).norm();
    return d >= lo && d <= hi;
  }
};

// u2 eliminated in closed form (over one turn), then a branch and bound over u3..u5 (each within
// its limits, or one turn where the range exceeds
// 2π) with second-order Taylor bounds; `tol` (m) is the gap left to the true extrema. The
// bounds are widened by a margin far above the IK's pose tolerance.
WristDistanceBounds wrist_distance_bounds(const ReducedChain& c, double tol);

}  // namespace freeswing
