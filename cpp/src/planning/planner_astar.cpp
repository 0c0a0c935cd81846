// `astar`: the traditional A* of the paper (Eq. 30): g = path length, h = Euclidean distance to
// the goal, every reachable cell passable, the IKPI ignored.
#include "freeswing/planning/planner.hpp"
#include "planning/grid_astar.hpp"

namespace freeswing {

namespace {

class AStarPlanner : public Planner {
 public:
  PlannerOutput solve(const PlanMap& m, const PlanRequest& q, float lo) override {
    // The objective: the length of the centre-to-centre cell path.
    return detail::solve_on_grid(
        m, q, lo, [](std::int64_t) { return 0.f; }, 0.f, [](std::int64_t) { return 0.0; },
        "no path: the goal cell is not connected to the start through reachable cells");
  }
};

}  // namespace

std::unique_ptr<Planner> make_astar_planner() { return std::make_unique<AStarPlanner>(); }

}  // namespace freeswing
