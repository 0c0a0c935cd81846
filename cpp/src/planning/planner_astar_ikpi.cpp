// `astar-ikpi`: the improved A* of the paper (Eq. 31): each step into cell e costs its length plus
// u(e) = r / U_e, accumulated in g; cells with U_e < U_min are impassable. The heuristic adds
// (r / U_max) per remaining step (at least the Chebyshev distance in cells) to the Euclidean
// distance: still a lower bound, so the path is optimal for this cost, with fewer expansions.
#include <algorithm>
#include <cmath>

#include "freeswing/planning/planner.hpp"
#include "planning/grid_astar.hpp"

namespace freeswing {

namespace {

class AStarIkpiPlanner : public Planner {
 public:
  PlannerOutput solve(const PlanMap& m, const PlanRequest& q, float lo) override {
    const GridSpec& g = m.grid;
    float u_max = 0.f;
    for (std::int64_t f = 0, n = g.size(); f < n; ++f)
      if (m.u[f] >= lo) u_max = std::max(u_max, m.u[f]);
    const float r = static_cast<float>(q.r);
    const float h_step = u_max > 0 && std::isfinite(u_max) ? r / u_max : 0.f;
    // The objective, in double: Σ (step length + r / U of the entered cell).
    return detail::solve_on_grid(
        m, q, lo, [&](std::int64_t f) { return r / m.u[f]; }, h_step,
        [&](std::int64_t f) { return q.r / double(m.u[f]); },
        "no path: the goal cell is not connected to the start through cells with U >= u_min");
  }
};

}  // namespace

std::unique_ptr<Planner> make_astar_ikpi_planner() { return std::make_unique<AStarIkpiPlanner>(); }

}  // namespace freeswing
