#pragma once
// The degraded workspace with integrated kinematics performance (DWWIKP, SPEC §6, paper §4.1):
// a voxel grid (the shared GridSpec) over the workspace of the arm with its failed joint locked;
// each reachable cell holds U_e, the minimum IKPI over the configurations that put the
// end-effector in it; NaN = unreachable.
//
//   monte-carlo     (the paper) U_e = min IKPI over the random samples whose end-effector lies
//                   in the cell. A sample-limited estimate: coverage ratio N / N_c is reported.
//   fixed-attitude  (default)   U_e = min IKPI over every IK solution of the locked arm that
//                   puts the end-effector at the cell centre with the attitude of the pose at
//                   failure (the pose the path follower will hold); no solution = unreachable.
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

#include "freeswing/grid.hpp"
#include "freeswing/ikpi.hpp"

namespace freeswing {

enum class MapMode { MonteCarlo, FixedAttitude };

MapMode parse_map_mode(const std::string& s);  // "monte-carlo" | "fixed-attitude"
const char* map_mode_name(MapMode m);

struct MapOptions {
  MapMode mode = MapMode::FixedAttitude;
  std::int64_t samples = 200000;  // Monte Carlo samples (the map itself in monte-carlo mode)
  std::uint64_t seed = 0;
  double cell = 0.5;  // m
  bool has_box = false;
  Eigen::Vector3d box_lo = Eigen::Vector3d::Zero(), box_hi = Eigen::Vector3d::Zero();  // m
  bool has_ranges = false;
  IkpiNormalization ranges;                   // used when has_ranges
  KappaScale kappa_scale = KappaScale::Log;   // when the ranges come from the samples
  double char_length = 0.0;                   // indices' length scale (0 = none, SPEC §2)
  double memory_cap_bytes = 2.0 * (1 << 30);  // everything of the grid's or samples' size
  std::int64_t chunk = 1 << 16;               // samples or cells per progress step
  // Called on the calling thread between chunks: stage name and fraction of it done.
  std::function<void(const char* stage, double fraction)> progress;
  // Tests only: keep the samples between the range pass and the map pass only if they fit in
  // this many bytes (otherwise they are recomputed; the result is the same).
  double sample_buffer_cap_bytes = 1e18;
};

// Bytes per cell of a map: the ikpi value layer is 4 (float); the extras are 16.
constexpr double kMapBytesPerCell = 4 + 4 + 3 * 4;

struct DwwikpMap {
  GridSpec grid;
  MapMode mode = MapMode::FixedAttitude;
  std::vector<float> ikpi;                // U_e, NaN = unreachable
  std::vector<std::int32_t> count;        // samples in the cell, or IK solutions at its centre
  // The three indices of the configuration that gave the cell's minimum (NaN if unreachable).
  std::vector<float> manipulability, condition_number, min_singular_value;
  IkpiNormalization normalization;
  std::int64_t samples = 0;
  Eigen::Vector3d sample_lo = Eigen::Vector3d::Constant(NAN), sample_hi = sample_lo;  // bbox (m)

  std::int64_t reachable_cells() const;
  double coverage_ratio() const { return grid.size() ? double(samples) / grid.size() : 0.0; }
};

// failed_joint 0-based; attitude = rotation of the end-effector pose at failure (base frame),
// used by fixed-attitude mode only. Throws InputError for bad arguments or the memory cap.
DwwikpMap build_dwwikp(const Robot& robot, int failed_joint, double locked_angle,
                       const Eigen::Matrix3d& attitude, const MapOptions& opt);

// The default box: the bounding box [lo, hi] snapped outwards to multiples of `cell`, so that
// a point on the hull still falls inside a cell.
void snapped_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell,
                 Eigen::Vector3d& box_lo, Eigen::Vector3d& box_hi);

}  // namespace freeswing
