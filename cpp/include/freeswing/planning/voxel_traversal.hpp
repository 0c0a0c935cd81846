#pragma once
// Exact voxel traversal of a straight segment (Amanatides & Woo 1987): visits, in order, every
// grid cell whose interior the segment crosses, with the parameter interval [t0, t1] ⊂ [0, 1]
// spent in it. Where the segment passes exactly through an edge or a corner of cells (within
// kTieEps in t, e.g. a 26-connected diagonal move between cell centres), all crossing axes step
// at once: the cells that only touch the segment at that edge/corner are not visited, since the
// segment has zero length in them.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "freeswing/core/grid.hpp"

namespace freeswing {

constexpr double kTieEps = 1e-9;  // in units of the segment parameter t

// visit(const Index3& cell, std::int64_t flat, double t0, double t1) -> bool (false = stop).
// Returns false if an endpoint lies outside the closed grid box or the visitor stopped early.
template <class Visit>
bool traverse_segment(const GridSpec& g, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                      Visit&& visit) {
  Eigen::Vector3d u0 = (p0 - g.origin) / g.cell, u1 = (p1 - g.origin) / g.cell;
  Index3 i;
  int step[3];
  double t_max[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    const double n = static_cast<double>(g.shape[a]);
    const double tol = 1e-9 * std::max(1.0, n);
    if (!(u0(a) >= -tol && u0(a) <= n + tol && u1(a) >= -tol && u1(a) <= n + tol)) return false;
    i[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(u0(a))), 0, g.shape[a] - 1);
    const double d = u1(a) - u0(a);
    if (d > 0) {
      step[a] = 1;
      t_max[a] = (static_cast<double>(i[a] + 1) - u0(a)) / d;
      t_delta[a] = 1.0 / d;
    } else if (d < 0) {
      step[a] = -1;
      t_max[a] = (static_cast<double>(i[a]) - u0(a)) / d;
      t_delta[a] = -1.0 / d;
    } else {
      step[a] = 0;
      t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  double t = 0.0;
  for (;;) {
    const double t_next = std::min({t_max[0], t_max[1], t_max[2]});
    if (t_next >= 1.0 - kTieEps) return visit(static_cast<const Index3&>(i), g.flat(i), t, 1.0);
    if (!visit(static_cast<const Index3&>(i), g.flat(i), t, t_next)) return false;
    for (int a = 0; a < 3; ++a) {
      if (t_max[a] <= t_next + kTieEps) {
        i[a] += step[a];
        t_max[a] += t_delta[a];
      }
    }
    if (!g.inside(i)) return true;  // left the box by rounding at the far end: done
    t = t_next;
  }
}

// True if every cell the segment crosses has value >= lo (NaN never passes).
inline bool segment_passable(const GridSpec& g, const float* u, float lo, const Eigen::Vector3d& p0,
                             const Eigen::Vector3d& p1) {
  return traverse_segment(g, p0, p1, [&](const Index3&, std::int64_t f, double, double) {
    return u[f] >= lo;
  });
}

}  // namespace freeswing
