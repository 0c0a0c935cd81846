#pragma once
// The degraded workspace with integrated kinematics performance (DWWIKP, docs/method.md §6, paper §4.1):
// a voxel grid (the shared GridSpec) over the workspace of the arm with its failed joint locked;
// each reachable cell holds U_e, the minimum IKPI over the configurations that put the
// end-effector in it; NaN = unreachable.
//
//   monte-carlo     (the paper) U_e = min IKPI over the random samples whose end-effector lies
//                   in the cell. A sample-limited estimate: coverage ratio N / N_c is reported.
//   fixed-attitude  (default)   U_e = min IKPI over every IK solution of the locked arm that
//                   puts the end-effector at the cell centre with the attitude of the pose at
//                   failure (the pose the path follower will hold); no solution = unreachable.
//   fixed-attitude-branch       what the path follower executes: ONE IK solution per cell, the
//                   one continuously connected to the start configuration (breadth-first
//                   continuation over the 26-connected grid, dwwikp_branch.hpp); U_e = its IKPI;
//                   cells the branch does not reach = unreachable.
//
// Both modes draw `samples` Monte Carlo configurations (sample k depends only on (seed, k)) for
// the normalization ranges (unless given) and the default box (the samples' bounding box, snapped
// outwards to multiples of the cell size). Everything is deterministic for a seed and any thread
// count: per-sample and per-cell work is independent, and the per-cell minima are reduced in
// sample order (ties keep the lowest sample index, or the first IK solution in solver order).
#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/arm_scale.hpp"
#include "freeswing/core/grid.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/dwwikp/ikpi.hpp"
#include "freeswing/ik/ik.hpp"

namespace freeswing {

class CollisionWorld;  // freeswing/collision/collision_world.hpp

enum class MapMode { MonteCarlo, FixedAttitude, FixedAttitudeBranch };

// "monte-carlo" | "fixed-attitude" | "fixed-attitude-branch"
MapMode parse_map_mode(const std::string& s);
const char* map_mode_name(MapMode m);

struct MapOptions {
  MapMode mode = MapMode::FixedAttitude;
  std::int64_t samples = 200000;  // Monte Carlo samples (the map itself in monte-carlo mode)
  std::uint64_t seed = 0;
  double cell = 0.0;  // m; 0 = default_cell(arm_reach(robot)) (arm_scale.hpp)
  bool has_box = false;
  Eigen::Vector3d box_lo = Eigen::Vector3d::Zero(), box_hi = Eigen::Vector3d::Zero();  // m
  bool has_ranges = false;
  IkpiNormalization ranges;                   // used when has_ranges
  KappaScale kappa_scale = KappaScale::Log;   // when the ranges come from the samples
  double char_length = 0.0;                   // indices' length scale (0 = none, docs/method.md §2)
  double memory_cap_bytes = caps::default_memory_budget();  // everything of the grid's or samples' size
  std::int64_t chunk = 1 << 16;               // samples or cells per progress step
  // Called on the calling thread between chunks: stage name and fraction of it done.
  std::function<void(const char* stage, double fraction)> progress;
  // fixed-attitude-branch: the arm's configuration (n angles, rad; the failed joint at the locked
  // angle) where the branch starts; its end-effector must lie in the map's box.
  Eigen::VectorXd branch_start;
  // fixed-attitude-branch: largest max-abs joint difference (rad) accepted between the solutions
  // of two face-neighbouring cells, per cell width of centre distance (edge and corner
  // neighbours: √2, √3 times it); 0 = default_branch_max_step(cell, reach) (arm_scale.hpp).
  double branch_max_step = 0.0;
  // fixed-attitude-branch, per cell (and the fallback when continuation cannot start): the start
  // configuration is carried to its cell's centre in Newton steps of at most branch_start_step
  // (m; 0 = default_branch_start_step(reach)) and branch_start_attitude_step (rad) of attitude,
  // each moving no joint by more than branch_start_joint_step (rad).
  double branch_start_step = 0.0;
  double branch_start_attitude_step = 0.5 * kRadPerDeg;
  double branch_start_joint_step = kBranchStartJointStep;
  // fixed-attitude modes: options of the locked-arm IK at the cell centres.
  IkOptions ik;
  // fixed-attitude-branch: true = solve every IK solution at every cell centre and pick the
  // nearest (the count layer then holds the solutions at each centre); false (default) = continue
  // the branch cell to cell by Newton from the neighbour it is reached from (count = 1 on the
  // branch). The per-cell solve is also the fallback when the start cannot be continued.
  bool branch_per_cell = false;
  // Obstacles and self-collision (may be null): a configuration that collides does not make its
  // cell reachable (monte-carlo: the sample is dropped; fixed-attitude: the IK solution is
  // dropped; branch: the branch does not enter the cell). The map's `collision` layer counts
  // what was dropped per cell. The world must outlive the call.
  const CollisionWorld* collision = nullptr;
  // Tests only: keep the samples between the range pass and the map pass only if they fit in
  // this many bytes (otherwise they are recomputed; the result is the same).
  double sample_buffer_cap_bytes = 1e18;
};

// Bytes per cell of a map: the ikpi value layer is 4 (float); the extras (count, three indices,
// collision) are 20.
constexpr double kMapBytesPerCell = 4 + 4 + 3 * 4 + 4;
// Per cell, for the mode (the branch mode adds its n-float configuration layer and its search).
double map_bytes_per_cell(MapMode mode, int joints);

// What the branch continuation did (fixed-attitude-branch only).
struct BranchInfo {
  std::int64_t start_cell = -1;       // flat index of the cell holding the start's end-effector
  double start_distance = NAN;        // rad: max-abs joint difference, start cell's solution vs
                                      // the start configuration continued to its centre
  bool start_continued = false;       // the Newton continuation to the centre succeeded
  double max_step = NAN;              // rad: the neighbour threshold used
  std::int64_t rejected_steps = 0;    // neighbour attempts refused (nearest solution too far)
  std::int64_t rejected_seams = 0;    // refused because another reached neighbour disagreed
  // Where the start cell's configuration is: the arm's own end-effector position (continuation;
  // NaN in per-cell mode, where it is the cell's centre).
  Eigen::Vector3d start_point = Eigen::Vector3d::Constant(NAN);
  bool per_cell = false;              // the branch came from the per-cell solve (not Newton
                                      // continuation between neighbours)
};

struct DwwikpMap {
  // Non-empty: the map cannot be built for this arm (fixed-attitude-branch: the branch cannot be
  // started from its configuration; why). A finding, not bad input: the layers are then not filled.
  std::string infeasible;
  GridSpec grid;
  MapMode mode = MapMode::FixedAttitude;
  std::vector<float> ikpi;                // U_e, NaN = unreachable
  std::vector<std::int32_t> count;        // samples in the cell, or IK solutions at its centre
  // The three indices of the configuration that gave the cell's minimum (NaN if unreachable).
  std::vector<float> manipulability, condition_number, min_singular_value;
  IkpiNormalization normalization;
  // Configurations dropped because they collide, per cell (samples, IK solutions at the centre,
  // or 1 when the branch's solution there collides); empty when no collision world was given.
  std::vector<std::int32_t> collision;
  std::int64_t samples = 0;
  // fixed-attitude: cells whose centre's solutions are a self-motion continuum (counted as one
  // family in `count`; the value is the minimum over its samples).
  std::int64_t continuum_cells = 0;
  Eigen::Vector3d sample_lo = Eigen::Vector3d::Constant(NAN), sample_hi = sample_lo;  // bbox (m)
  // fixed-attitude-branch: the branch configuration of each cell, cells × joints floats (rad,
  // cell-major: branch_q[c * joints + i]); NaN where unreachable. Empty in the other modes.
  int joints = 0;
  std::vector<float> branch_q;
  BranchInfo branch;
  // A map read back from summary.json (summary_reader.hpp) has no layers, only their counts
  // (-1: counted from the layers).
  std::int64_t reachable_as_read = -1, collision_cells_as_read = -1;

  std::int64_t reachable_cells() const;
  double coverage_ratio() const { return grid.size() ? double(samples) / grid.size() : 0.0; }
};

// failed_joint 0-based; attitude = rotation of the end-effector pose at failure (base frame),
// used by the fixed-attitude modes only. Throws InputError for bad arguments or the memory cap.
DwwikpMap build_dwwikp(const Robot& robot, int failed_joint, double locked_angle,
                       const Eigen::Matrix3d& attitude, const MapOptions& opt);

// The default box: the bounding box [lo, hi] snapped outwards to multiples of `cell`, so that
// a point on the hull still falls inside a cell.
void snapped_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell,
                 Eigen::Vector3d& box_lo, Eigen::Vector3d& box_hi);

}  // namespace freeswing
