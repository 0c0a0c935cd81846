#pragma once
// Wraps any OMPL geometric planner as a freeswing Planner on the DWWIKP map (planner_ompl.cpp).
#ifdef FREESWING_HAVE_OMPL
#include <ompl/base/Planner.h>

#include <map>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "freeswing/planning/planner.hpp"

namespace freeswing {
std::unique_ptr<Planner> make_ompl_planner(ompl::base::PlannerAllocator alloc);
// The planner's own ParamSet (names, defaults, range suggestions), read from an instance.
std::vector<PlannerParam> ompl_planner_params(const ompl::base::PlannerAllocator& alloc);
// Sets the request's params on an OMPL planner (InputError naming a refused one).
void apply_ompl_params(ompl::base::Planner& planner, const std::map<std::string, std::string>& params);
// Holds for one OMPL run: OMPL draws every generator's seed from one process-wide sequence, so
// the sequence is restarted from the request's seed at the start of each run and the runs of the
// process take turns (a run's samples then depend on its seed only, not on the runs before it).
std::unique_lock<std::mutex> seeded_ompl_run(std::uint64_t seed);
// The same planners in the locked arm's joint space (planner_ompl_joint.cpp).
std::unique_ptr<Planner> make_ompl_joint_planner(ompl::base::PlannerAllocator alloc);
}  // namespace freeswing
#endif
