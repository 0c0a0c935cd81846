#pragma once
// Defaults that follow from the size of the arm (docs/defaults.md). A 1 m arm needs cells, steps
// and tolerances in proportion to its size, not a 17 m space arm's; each rule below gives the
// paper's value on its reference arm (ssrms_bupt, reach 12.6 m).
#include <cstdint>

namespace freeswing {

class Robot;

// Reach (m): the sum of the distances between consecutive joint-frame origins, the last to the
// end-effector. Each joint turns about an axis through its frame's origin, so each distance is
// the same in every configuration, and the sum bounds the end-effector's distance from J1's frame
// origin (10–15 % above the sampled maximum on ssrms_bupt, canadarm2, Panda and xArm7).
double arm_reach(const Robot& robot);

// Cell side (m) of the lock-angle grid and of the map: reach / 25 to two significant digits
// (0.5 m on ssrms_bupt, the paper's; 0.044 m on the Panda, 0.033 m on the xArm7). The workspace
// then spans about 45 cells across on every arm.
double default_cell(double reach);

// Lock-angle Monte Carlo samples per candidate angle and seed: 10 per 3 cells of the common grid,
// rounded up to a multiple of 10 000 (400 000 on the reference arm's 120 000 cells of 0.5 m: the
// count docs/lock_angle.md found trustworthy; the paper's 50 000 is noise-limited). The cell
// count of the default grid is about the same on every arm, so is this.
std::int64_t default_lock_samples(std::int64_t grid_cells);

// Branch map: largest joint change (rad) accepted between the solutions of neighbouring cells:
// 25° for a cell of reach / 25.2 (0.5 m on the reference arm, where neighbouring branch cells
// differ by a median 8–9° and a 90th percentile 15–20°), in proportion to cell / reach, clamped
// to [2°, 45°].
double default_branch_max_step(double cell, double reach);

// Branch map: the start configuration is carried to its cell's centre in Newton steps of at most
// this length (m): reach / 600 (2 cm on the reference arm), and 0.5° of attitude, each step
// moving no joint by more than kBranchStartJointStep.
double default_branch_start_step(double reach);
constexpr double kBranchStartJointStep = 2.0 * 3.14159265358979323846 / 180.0;  // rad

}  // namespace freeswing
