#pragma once
// Wraps any OMPL geometric planner as a freeswing Planner on the DWWIKP map (planner_ompl.cpp).
#ifdef FREESWING_HAVE_OMPL
#include <ompl/base/Planner.h>

#include <memory>

#include "freeswing/planning/planner.hpp"

namespace freeswing {
std::unique_ptr<Planner> make_ompl_planner(ompl::base::PlannerAllocator alloc);
// The same planners in the locked arm's joint space (planner_ompl_joint.cpp).
std::unique_ptr<Planner> make_ompl_joint_planner(ompl::base::PlannerAllocator alloc);
}
#endif
