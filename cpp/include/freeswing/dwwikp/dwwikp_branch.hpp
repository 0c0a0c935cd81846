#pragma once
// The fixed-attitude-branch DWWIKP (docs/dwwikp.md): the map of what the path follower executes.
// The follower (trajectory.hpp) tracks the path by Newton from the previous point, so the arm
// stays on the IK branch it starts on; a cell is useful only if that branch reaches it.
//
//  1. every IK solution of the locked arm at every cell centre (attitude at failure), by the
//     batched IK of LockedCellSolver (parallel, deterministic);
//  2. the start cell (the one holding the start configuration's end-effector) takes the solution
//     nearest the start configuration continued by Newton to the cell centre;
//  3. breadth-first continuation over the 26-connected grid, in a fixed order (serial): a newly
//     reached cell takes its solution nearest (max-abs joint difference, no wrapping: a joint
//     cannot pass its limits) to the solution of the cell it is reached from, accepted only if
//       - the difference is below `max_step` per cell width of distance between the two
//         centres (√2 or √3 steps to an edge or corner neighbour: a bound on the joint change
//         per distance the end-effector travels),
//       - Newton continuation from the parent's solution along the straight segment between the
//         two centres (steps of cell/4, as the follower tracks) ends on that same solution
//         (no fold or joint limit in between: nearest-solution alone can jump branches), and
//       - it differs by less than that bound from every neighbour already on the branch (no
//         seams between branch cells);
//     else the cell may still be reached later from another neighbour;
//  4. U_e = the IKPI of the cell's branch solution (in parallel); count = solutions at the centre.
#include <string>

#include "freeswing/core/arm_scale.hpp"
#include "freeswing/dwwikp/dwwikp.hpp"

namespace freeswing {

// Fills the layers of `m` (grid, normalization set; layers allocated by the caller) and
// m.branch_q / m.branch. Sets m.infeasible (and stops) if the start is outside the box or its
// cell holds no solution on its branch: a finding about the arm, not bad input. Checks
// opt.memory_cap_bytes before storing each chunk of solutions.
void fill_branch_map(const Robot& robot, int failed_joint, double locked_angle,
                     const Eigen::Matrix3d& attitude, const MapOptions& opt, DwwikpMap& m);

// Whether the branch of map `m` reaches the point p at `attitude` within the joint limits, as the
// path follower (trajectory.hpp) would: the branch configuration of p's cell, continued by Newton
// (steps of at most a quarter cell, each joint moving at most 2 deg a step) from where it was
// computed (the cell's centre, or the arm's own position in the start cell) to p. Returns "" if
// it does (and p's configuration in *q_out) or if p's cell is not on the branch (the planner
// says so), else why not: the joint that would pass its limit, or the fold the branch meets.
std::string branch_reaches(const Robot& robot, int failed_joint, const DwwikpMap& m,
                           const Eigen::Matrix3d& attitude, const Eigen::Vector3d& p,
                           Eigen::VectorXd* q_out = nullptr);

}  // namespace freeswing
