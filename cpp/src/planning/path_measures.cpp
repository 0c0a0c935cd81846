// Measures of a polyline on the map at cell resolution: the cells each segment crosses (exact
// voxel traversal), the IKPI of each, and ∫ (1 + r/U) ds.
#include <cmath>
#include <limits>

#include "freeswing/planning/planner.hpp"
#include "freeswing/planning/voxel_traversal.hpp"

namespace freeswing {

PathMeasures measure_path(const PlanMap& m, const std::vector<Eigen::Vector3d>& path, double r,
                          double u_min, PathProfile* prof) {
  PathMeasures pm;
  if (prof) *prof = PathProfile{};
  std::int64_t last = -1, reachable = 0;
  double s = 0, sum_u = 0, min_u = std::numeric_limits<double>::infinity();
  auto enter = [&](std::int64_t f, double s0, double s1) {
    if (f == last) {  // the same cell continues across a waypoint
      if (prof) prof->s1.back() = s1;
      return;
    }
    last = f;
    const float u = m.u[f];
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
    if (prof) {
      prof->cells.push_back(f);
      prof->s0.push_back(s0);
      prof->s1.push_back(s1);
      prof->u.push_back(u);
    }
  };
  if (path.size() == 1) {
    Index3 i;
    pm.inside = m.grid.locate(path[0], i);
    if (pm.inside) enter(m.grid.flat(i), 0, 0);
  }
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector3d &a = path[k - 1], &b = path[k];
    const double len = (b - a).norm();
    if (len == 0) continue;
    const bool ok = traverse_segment(m.grid, a, b, [&](const Index3&, std::int64_t f, double t0, double t1) {
      enter(f, s + t0 * len, s + t1 * len);
      const float u = m.u[f];
      pm.cost += (t1 - t0) * len * ((u > 0) ? 1.0 + r / u : std::numeric_limits<double>::infinity());
      return true;
    });
    if (!ok) pm.inside = false;
    s += len;
  }
  pm.length_m = s;
  if (!pm.inside) pm.cost = std::numeric_limits<double>::infinity();
  pm.min_ikpi = reachable ? min_u : std::numeric_limits<double>::quiet_NaN();
  pm.mean_ikpi = reachable ? sum_u / reachable : std::numeric_limits<double>::quiet_NaN();
  return pm;
}

}  // namespace freeswing
