// The registry of planners by name: one line per planner.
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
static std::unique_ptr<Planner> ompl_planner() {
  return make_ompl_planner([](const ompl::base::SpaceInformationPtr& si) { return std::make_shared<P>(si); });
}
template <class P>
static std::unique_ptr<Planner> ompl_joint_planner() {
  return make_ompl_joint_planner([](const ompl::base::SpaceInformationPtr& si) { return std::make_shared<P>(si); });
}
#endif

const std::vector<PlannerInfo>& planner_registry() {
  static const std::vector<PlannerInfo> table = {
      {"astar", "traditional A* (paper Eq. 30): shortest path through reachable cells", make_astar_planner},
      {"astar-ikpi", "improved A* (paper Eq. 31): length + r/U per step, cells below u_min impassable",
       make_astar_ikpi_planner},
#ifdef FREESWING_HAVE_OMPL
      {"ompl:RRTstar", "OMPL RRT*, objective integral of (1 + r/U) ds, U >= u_min", ompl_planner<ompl::geometric::RRTstar>},
      {"ompl:PRMstar", "OMPL PRM*, objective integral of (1 + r/U) ds, U >= u_min", ompl_planner<ompl::geometric::PRMstar>},
      {"ompl:BITstar", "OMPL BIT*, objective integral of (1 + r/U) ds, U >= u_min", ompl_planner<ompl::geometric::BITstar>},
      {"ompl:InformedRRTstar", "OMPL Informed RRT*, objective integral of (1 + r/U) ds, U >= u_min",
       ompl_planner<ompl::geometric::InformedRRTstar>},
      {"ompl-joint:RRTConnect",
       "OMPL RRT-Connect in the locked arm's joint space (n-1 free joints) to a collision-free IK "
       "solution at the goal; collision-checked states and certified motions; no map constraint",
       ompl_joint_planner<ompl::geometric::RRTConnect>},
      {"ompl-joint:RRTstar",
       "OMPL RRT* in the locked arm's joint space, shortest joint path; otherwise as ompl-joint:RRTConnect",
       ompl_joint_planner<ompl::geometric::RRTstar>},
#endif
  };
  return table;
}

std::vector<std::string> planner_names() {
  std::vector<std::string> n;
  for (const auto& p : planner_registry()) n.push_back(p.name);
  return n;
}

const PlannerInfo& find_planner(const std::string& name) {
  for (const auto& p : planner_registry())
    if (p.name == name) return p;
  std::string known;
  for (const auto& p : planner_registry()) known += (known.empty() ? "" : ", ") + p.name;
  throw InputError("planner: unknown planner '" + name + "' (known: " + known + ")");
}

}  // namespace freeswing
