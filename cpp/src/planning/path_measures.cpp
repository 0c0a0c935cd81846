// Measures of a polyline on the map at cell resolution: the cells each segment traverses (voxel
// traversal in the request's geometry: by default every cell the segment touches, faces, edges
// and corners included), the IKPI of each, and ∫ (1 + r/U) ds.
#include <algorithm>
#include <cmath>
#include <limits>

#include "freeswing/planning/planner.hpp"
#include "freeswing/planning/voxel_traversal.hpp"

namespace freeswing {

PathMeasures measure_path(const PlanMap& m, const std::vector<Eigen::Vector3d>& path, double r,
                          double u_min, PathProfile* prof, Traversal mode) {
  PathMeasures pm;
  PathProfile local;
  PathProfile& P = prof ? *prof : local;
  P = PathProfile{};
  // Entries whose stretch reaches the current arc length: a cell met again there (the same cell
  // across a waypoint, or a cell touched at a point and then crossed) continues its entry.
  std::vector<std::size_t> open;
  auto enter = [&](std::int64_t f, double s0, double s1) {
    constexpr double eps = 1e-12;
    open.erase(std::remove_if(open.begin(), open.end(), [&](std::size_t e) { return P.s1[e] < s0 - eps; }),
               open.end());
    for (std::size_t e : open)
      if (P.cells[e] == f) {
        P.s1[e] = std::max(P.s1[e], s1);
        return;
      }
    open.push_back(P.cells.size());
    P.cells.push_back(f);
    P.s0.push_back(s0);
    P.s1.push_back(s1);
    P.u.push_back(m.u[f]);
  };
  auto rate = [&](float u) { return u > 0 ? 1.0 + r / u : std::numeric_limits<double>::infinity(); };
  if (path.size() == 1) {
    Index3 i;
    pm.inside = m.grid.locate(path[0], i);
    if (pm.inside) enter(m.grid.flat(i), 0, 0);
  }
  double s = 0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector3d &a = path[k - 1], &b = path[k];
    const double len = (b - a).norm();
    if (len == 0) continue;
    // Cells sharing one parameter interval (a segment along a face) are crossed together: the
    // stretch costs the worst of them.
    double g0 = 0, g1 = 0, grate = 0;
    const bool ok = traverse_segment(m.grid, a, b, mode, [&](const Index3&, std::int64_t f, double t0, double t1) {
      enter(f, s + t0 * len, s + t1 * len);
      if (t1 > t0) {
        if (t0 == g0 && t1 == g1) {
          grate = std::max(grate, rate(m.u[f]));
        } else {
          pm.cost += (g1 - g0) * len * grate;
          g0 = t0, g1 = t1, grate = rate(m.u[f]);
        }
      }
      return true;
    });
    pm.cost += (g1 - g0) * len * grate;
    if (!ok) pm.inside = false;
    s += len;
  }
  std::int64_t reachable = 0;
  double sum_u = 0, min_u = std::numeric_limits<double>::infinity();
  for (float u : P.u) {
    ++pm.cells_passed;
    if (std::isnan(u)) {
      ++pm.cells_unreachable;
      ++pm.cells_below_u_min;
    } else {
      ++reachable;
      sum_u += u;
      min_u = std::min(min_u, double(u));
      if (u < u_min) ++pm.cells_below_u_min;
    }
  }
  pm.length_m = s;
  if (!pm.inside) pm.cost = std::numeric_limits<double>::infinity();
  pm.min_ikpi = reachable ? min_u : std::numeric_limits<double>::quiet_NaN();
  pm.mean_ikpi = reachable ? sum_u / reachable : std::numeric_limits<double>::quiet_NaN();
  return pm;
}

}  // namespace freeswing
