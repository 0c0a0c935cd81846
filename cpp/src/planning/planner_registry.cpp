// The registry of planners by name: one entry per planner, with its spec and parameters.
#include "freeswing/core/error.hpp"
#include "freeswing/planning/planner.hpp"

#ifdef FREESWING_HAVE_OMPL
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include "detail/planner_ompl.hpp"
#endif

namespace freeswing {

std::unique_ptr<Planner> make_astar_planner();       // planner_astar.cpp
std::unique_ptr<Planner> make_astar_ikpi_planner();  // planner_astar_ikpi.cpp

#ifdef FREESWING_HAVE_OMPL
template <class P>
static ompl::base::PlannerAllocator allocator() {
  return [](const ompl::base::SpaceInformationPtr& si) { return std::make_shared<P>(si); };
}
#endif

const std::vector<PlannerInfo>& planner_registry() {
  // {name, description, honours_u_min, uses_time_limit, proves_infeasibility, joint_space, params}
  static const std::vector<PlannerInfo> table = [] {
    std::vector<PlannerInfo> v = {
        {{"astar", "traditional A* (paper Eq. 30): shortest path through reachable cells", false, false, true, false, {}},
         make_astar_planner},
        {{"astar-ikpi", "improved A* (paper Eq. 31): length + r/U per step, cells below u_min impassable", true,
          false, true, false, {}},
         make_astar_ikpi_planner},
    };
#ifdef FREESWING_HAVE_OMPL
    auto ompl = [&v](const char* name, const char* what, ompl::base::PlannerAllocator alloc) {
      v.push_back({{name, std::string("OMPL ") + what + ", objective integral of (1 + r/U) ds, U >= u_min", true,
                    true, false, false, ompl_planner_params(alloc)},
                   [alloc] { return make_ompl_planner(alloc); }});
    };
    ompl("ompl:RRTstar", "RRT*", allocator<ompl::geometric::RRTstar>());
    ompl("ompl:PRMstar", "PRM*", allocator<ompl::geometric::PRMstar>());
    ompl("ompl:BITstar", "BIT*", allocator<ompl::geometric::BITstar>());
    ompl("ompl:InformedRRTstar", "Informed RRT*", allocator<ompl::geometric::InformedRRTstar>());
    auto joint = [&v](const char* name, const char* what, bool anytime, ompl::base::PlannerAllocator alloc) {
      v.push_back({{name, what, false, anytime, false, true, ompl_planner_params(alloc)},
                   [alloc] { return make_ompl_joint_planner(alloc); }});
    };
    joint("ompl-joint:RRTConnect",
          "OMPL RRT-Connect in the locked arm's joint space (n-1 free joints) to a collision-free IK "
          "solution at the goal; collision-checked states and certified motions; no map constraint",
          false, allocator<ompl::geometric::RRTConnect>());
    joint("ompl-joint:RRTstar",
          "OMPL RRT* in the locked arm's joint space, shortest joint path; otherwise as ompl-joint:RRTConnect",
          true, allocator<ompl::geometric::RRTstar>());
#endif
    return v;
  }();
  return table;
}

std::vector<std::string> planner_names() {
  std::vector<std::string> n;
  for (const auto& p : planner_registry()) n.push_back(p.spec.name);
  return n;
}

const PlannerInfo& find_planner(const std::string& name) {
  for (const auto& p : planner_registry())
    if (p.spec.name == name) return p;
  std::string known;
  for (const auto& p : planner_registry()) known += (known.empty() ? "" : ", ") + p.spec.name;
  throw InputError("planner: unknown planner '" + name + "' (known: " + known + ")");
}

}  // namespace freeswing
