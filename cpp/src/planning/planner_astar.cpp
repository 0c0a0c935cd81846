// `astar`: the traditional A* of the paper (Eq. 30): g = path length, h = Euclidean distance to
// the goal, every reachable cell passable, the IKPI ignored.
#include "freeswing/planning/planner.hpp"
#include "detail/grid_astar.hpp"

namespace freeswing {

namespace {

class AStarPlanner : public Planner {
 public:
  PlannerOutput solve(const PlanMap& m, const PlanRequest& q, float lo) override {
    const GridSpec& g = m.grid;
    Index3 si, ti;
    g.locate(q.start, si);
    g.locate(q.goal, ti);
    std::vector<std::int64_t> cells;
    detail::AStarStats st;
    PlannerOutput out;
    out.found = detail::grid_astar(
        g, g.flat(si), g.flat(ti), [&](std::int64_t f) { return m.u[f] >= lo; },
        [](std::int64_t) { return 0.f; }, 0.f, q.memory_cap, cells, st, q.corner_cutting);
    out.expansions = st.expansions;
    out.state_bytes_per_cell = st.bytes_per_cell;
    if (!out.found) {
      out.status = "no path: the goal cell is not connected to the start through reachable cells";
      return out;
    }
    out.status = "exact solution";
    out.waypoints = detail::cell_path_waypoints(g, cells, q.start, q.goal);
    double len = 0;  // the objective: length of the centre-to-centre cell path
    for (std::size_t k = 1; k < cells.size(); ++k)
      len += (g.center(g.unflat(cells[k])) - g.center(g.unflat(cells[k - 1]))).norm();
    out.search_cost = len;
    return out;
  }
};

}  // namespace

std::unique_ptr<Planner> make_astar_planner() { return std::make_unique<AStarPlanner>(); }

}  // namespace freeswing
