// Point reduction (paper §4.2.3): greedy farthest-valid shortcut over the waypoints.
#include "freeswing/planning/planner.hpp"
#include "freeswing/planning/voxel_traversal.hpp"

namespace freeswing {

std::vector<Eigen::Vector3d> reduce_path(const PlanMap& m, const std::vector<Eigen::Vector3d>& path,
                                         float lo, Traversal mode) {
  if (path.size() <= 2) return path;
  std::vector<Eigen::Vector3d> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    // Farthest later point reachable by one passable straight segment; the next point is kept
    // regardless (an input segment that is itself impassable is not made worse).
    while (j > i + 1 && !segment_passable(m.grid, m.u, lo, path[i], path[j], mode)) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

}  // namespace freeswing
