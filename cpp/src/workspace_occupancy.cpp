#include "freeswing/workspace_occupancy.hpp"

#include <cmath>

#include "freeswing/error.hpp"
#include "freeswing/kinematics.hpp"
#include "freeswing/sampling.hpp"

namespace freeswing {

namespace {
constexpr std::int64_t kChunk = 1 << 15;  // samples per parallel chunk (bounds scratch memory)
}

WorkspaceOccupancy::WorkspaceOccupancy(const Robot& robot, int locked, std::vector<double> angles,
                                       GridSpec grid, std::uint64_t seed, double memory_cap_bytes)
    : robot_(robot), locked_(locked), angles_(std::move(angles)), grid_(grid), seed_(seed) {
  require(locked >= 0 && locked < robot.n(), "failed_joint: out of range");
  require(!angles_.empty(), "angles: no candidate angles");
  for (double a : angles_) require(std::isfinite(a), "angles: must be finite (rad)");
  grid_.validate("grid");
  grid_.check_memory(static_cast<double>(angles_.size()), memory_cap_bytes, "workspace grid");
  marks_.assign(angles_.size(), std::vector<std::uint8_t>(grid_.size(), 0));
  outside_.assign(angles_.size(), 0);
  count_.assign(angles_.size(), 0);
}

GridSpec WorkspaceOccupancy::common_grid(const Robot& robot, int locked,
                                         const std::vector<double>& angles, double cell,
                                         std::uint64_t seed, std::int64_t pilot) {
  require(std::isfinite(cell) && cell > 0, "cell: must be a positive length (m)");
  require(!angles.empty(), "angles: no candidate angles");
  const int n = robot.n();
  const JointMask mask = 1u << locked;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (double a : angles) {
    std::vector<double> lq(n, a);
#pragma omp parallel
    {
      Eigen::Vector3d tlo = Eigen::Vector3d::Constant(INFINITY), thi = -tlo;
      std::vector<double> q(n);
#pragma omp for schedule(static) nowait
      for (std::int64_t k = 0; k < pilot; ++k) {
        // A different stream from the volume samples (seed ^ const) so the pad is honest.
        sample_configuration(robot, mask, lq.data(), seed ^ 0xB0B5EEDull, k, q.data());
        const Eigen::Vector3d p = position(robot, q.data());
        tlo = tlo.cwiseMin(p);
        thi = thi.cwiseMax(p);
      }
#pragma omp critical
      {
        lo = lo.cwiseMin(tlo);
        hi = hi.cwiseMax(thi);
      }
    }
  }
  // Pad: 3% of the extent and one cell per side, then snap the origin to a multiple of `cell`
  // so grids of different studies with the same cell line up.
  const Eigen::Vector3d pad = 0.03 * (hi - lo) + Eigen::Vector3d::Constant(cell);
  lo -= pad;
  hi += pad;
  for (int a = 0; a < 3; ++a) lo(a) = std::floor(lo(a) / cell) * cell;
  return GridSpec::covering(lo, hi, cell);
}

void WorkspaceOccupancy::add_samples(std::int64_t N) {
  require(N >= 0, "samples: must be >= 0");
  const int n = robot_.n();
  const JointMask mask = 1u << locked_;
  std::vector<std::int64_t> cell(std::min(N, kChunk));
  for (size_t c = 0; c < angles_.size(); ++c) {
    std::vector<double> lq(n, angles_[c]);
    for (std::int64_t first = 0; first < N; first += kChunk) {
      const std::int64_t m = std::min(kChunk, N - first);
#pragma omp parallel
      {
        std::vector<double> q(n);
#pragma omp for schedule(static)
        for (std::int64_t k = 0; k < m; ++k) {
          sample_configuration(robot_, mask, lq.data(), seed_, samples_ + first + k, q.data());
          Index3 i;
          cell[k] = grid_.locate(position(robot_, q.data()), i) ? grid_.flat(i) : -1;
        }
      }
      auto& marks = marks_[c];
      for (std::int64_t k = 0; k < m; ++k) {  // serial: order-independent and cheap
        if (cell[k] < 0) {
          ++outside_[c];
        } else if (!marks[cell[k]]) {
          marks[cell[k]] = 1;
          ++count_[c];
        }
      }
    }
  }
  samples_ += N;
}

std::vector<std::int64_t> WorkspaceOccupancy::occupied() const { return count_; }

}  // namespace freeswing
