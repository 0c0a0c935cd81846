// The registry of planners by name: one entry per planner, with its spec and parameters.
#include "freeswing/core/error.hpp"
#include "freeswing/planning/planner.hpp"

#ifdef FREESWING_HAVE_OMPL
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include "planning/planner_ompl.hpp"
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

namespace {
// One registry entry; `describe` sets the spec's fields by name (what the planner does).
PlannerInfo entry(const std::string& name, const std::string& what, const std::function<void(PlannerSpec&)>& describe,
                  std::function<std::unique_ptr<Planner>()> make) {
  PlannerInfo p;
  p.spec.name = name;
  p.spec.description = what;
  describe(p.spec);
  p.make = std::move(make);
  return p;
}

Registry<PlannerInfo>& registry() {
  static Registry<PlannerInfo> table{[] {
    std::vector<PlannerInfo> v = {
        entry("astar", "traditional A* (paper Eq. 30): shortest path through reachable cells",
              [](PlannerSpec& s) { s.honours_u_min = false, s.proves_infeasibility = true; }, make_astar_planner),
        entry("astar-ikpi", "improved A* (paper Eq. 31): length + r/U per step, cells below u_min impassable",
              [](PlannerSpec& s) { s.honours_u_min = true, s.proves_infeasibility = true; }, make_astar_ikpi_planner),
    };
#ifdef FREESWING_HAVE_OMPL
    auto ompl = [&v](const char* name, const char* what, ompl::base::PlannerAllocator alloc) {
      v.push_back(entry(name, std::string("OMPL ") + what + ", objective integral of (1 + r/U) ds, U >= u_min",
                        [&](PlannerSpec& s) {
                          s.honours_u_min = true, s.uses_time_limit = true, s.params = ompl_planner_params(alloc);
                        },
                        [alloc] { return make_ompl_planner(alloc); }));
    };
    ompl("ompl:RRTstar", "RRT*", allocator<ompl::geometric::RRTstar>());
    ompl("ompl:PRMstar", "PRM*", allocator<ompl::geometric::PRMstar>());
    ompl("ompl:BITstar", "BIT*", allocator<ompl::geometric::BITstar>());
    ompl("ompl:InformedRRTstar", "Informed RRT*", allocator<ompl::geometric::InformedRRTstar>());
    auto joint = [&v](const char* name, const char* what, bool anytime, ompl::base::PlannerAllocator alloc) {
      v.push_back(entry(name, what,
                        [&](PlannerSpec& s) {
                          s.honours_u_min = false, s.uses_time_limit = anytime, s.joint_space = true;
                          s.params = ompl_planner_params(alloc);
                        },
                        [alloc] { return make_ompl_joint_planner(alloc); }));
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
  }()};
  return table;
}
}  // namespace

const std::vector<PlannerInfo>& planner_registry() { return registry().entries(); }

void register_planner(PlannerInfo info) { registry().add(named_with_factory(std::move(info), "planner")); }

std::vector<std::string> planner_names() { return registry().names(); }

const PlannerInfo& find_planner(const std::string& name) {
  return registry().get<InputError>(
      name, [&](const std::string& known) { return "planner: unknown planner '" + name + "' (known: " + known + ")"; });
}

}  // namespace freeswing
