#pragma once
// The one voxel grid type shared by the lock-angle study, the DWWIKP maps and the planners.
// Cells are indexed (ix, iy, iz) with ix fastest-varying LAST (C order, like numpy's
// array[ix, iy, iz]): flat = (ix * ny + iy) * nz + iz. Cell (ix, iy, iz) spans
// origin + cell·[ix, ix+1) × … ; its centre is origin + cell·(i + ½).
// The value layer is float (4 bytes per cell), NaN = unreachable.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace freeswing {

using Index3 = std::array<std::int64_t, 3>;

struct GridSpec {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // m, the min corner of cell (0, 0, 0)
  double cell = 0.5;                                 // m, cube side
  Index3 shape{0, 0, 0};

  std::int64_t size() const { return shape[0] * shape[1] * shape[2]; }
  std::int64_t flat(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
    return (ix * shape[1] + iy) * shape[2] + iz;
  }
  std::int64_t flat(const Index3& i) const { return flat(i[0], i[1], i[2]); }
  Index3 unflat(std::int64_t f) const {
    return {f / (shape[1] * shape[2]), (f / shape[2]) % shape[1], f % shape[2]};
  }
  bool inside(const Index3& i) const {
    return i[0] >= 0 && i[1] >= 0 && i[2] >= 0 && i[0] < shape[0] && i[1] < shape[1] &&
           i[2] < shape[2];
  }
  // Cell containing point p; false if p lies outside the grid.
  bool locate(const Eigen::Vector3d& p, Index3& out) const;
  Eigen::Vector3d center(const Index3& i) const {
    return origin + cell * Eigen::Vector3d(i[0] + 0.5, i[1] + 0.5, i[2] + 0.5);
  }
  Eigen::Vector3d max_corner() const {
    return origin + cell * Eigen::Vector3d(shape[0], shape[1], shape[2]);
  }

  // The grid of cubes of side `cell` that covers the box [lo, hi] (origin = lo).
  static GridSpec covering(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell);

  // Throws InputError (naming `what`) unless size()·bytes_per_cell ≤ cap_bytes. Call before
  // allocating anything of the grid's size.
  void check_memory(double bytes_per_cell, double cap_bytes, const std::string& what) const;
  void validate(const std::string& what) const;  // finite origin, cell > 0, shape ≥ 1
};

}  // namespace freeswing
