// `astar-ikpi`: the improved A* of the paper (Eq. 31): each step into cell e costs its length plus
// u(e) = r / U_e, accumulated in g; cells with U_e < U_min are impassable. The heuristic adds
// (r / U_max) per remaining step (at least the Chebyshev distance in cells) to the Euclidean
// distance: still a lower bound, so the path is optimal for this cost, with fewer expansions.
#include <algorithm>
#include <cmath>

#include "freeswing/planning/planner.hpp"
#include "detail/grid_astar.hpp"

namespace freeswing {

namespace {

class AStarIkpiPlanner : public Planner {
 public:
  PlannerOutput solve(const PlanMap& m, const PlanRequest& q, float lo) override {
    const GridSpec& g = m.grid;
    Index3 si, ti;
    g.locate(q.start, si);
    g.locate(q.goal, ti);
    float u_max = 0.f;
    for (std::int64_t f = 0, n = g.size(); f < n; ++f)
      if (m.u[f] >= lo) u_max = std::max(u_max, m.u[f]);
    const float r = static_cast<float>(q.r);
    const float h_step = u_max > 0 && std::isfinite(u_max) ? r / u_max : 0.f;
    std::vector<std::int64_t> cells;
    detail::AStarStats st;
    PlannerOutput out;
    out.found = detail::grid_astar(
        g, g.flat(si), g.flat(ti), [&](std::int64_t f) { return m.u[f] >= lo; },
        [&](std::int64_t f) { return r / m.u[f]; }, h_step, q.memory_cap, cells, st, q.corner_cutting);
    out.expansions = st.expansions;
    out.state_bytes_per_cell = st.bytes_per_cell;
    if (!out.found) {
      out.status = "no path: the goal cell is not connected to the start through cells with U >= u_min";
      return out;
    }
    out.status = "exact solution";
    out.waypoints = detail::cell_path_waypoints(g, cells, q.start, q.goal);
    double c = 0;  // the objective, in double: Σ (step length + r / U of the entered cell)
    for (std::size_t k = 1; k < cells.size(); ++k)
      c += (g.center(g.unflat(cells[k])) - g.center(g.unflat(cells[k - 1]))).norm() +
           q.r / double(m.u[cells[k]]);
    out.search_cost = c;
    return out;
  }
};

}  // namespace

std::unique_ptr<Planner> make_astar_ikpi_planner() { return std::make_unique<AStarIkpiPlanner>(); }

}  // namespace freeswing
