#pragma once
// Wraps any OMPL geometric planner as a freeswing Planner on the DWWIKP map (planner_ompl.cpp).
#ifdef FREESWING_HAVE_OMPL
#include <ompl/base/Planner.h>

#include <memory>
#include <vector>

#include "freeswing/planning/planner.hpp"

namespace freeswing {
std::unique_ptr<Planner> make_ompl_planner(ompl::base::PlannerAllocator alloc);
// The planner's own ParamSet (names, defaults, range suggestions), read from an instance.
std::vector<PlannerParam> ompl_planner_params(const ompl::base::PlannerAllocator& alloc);
}  // namespace freeswing
#endif
