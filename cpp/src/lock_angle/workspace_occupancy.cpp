#include "freeswing/lock_angle/workspace_occupancy.hpp"

#include <cmath>

#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/sampling.hpp"

namespace freeswing {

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

// Common random numbers make every candidate share the healthy joints of sample k, so the
// end-effector position factors as p = A.p + A.R · Rz(θ_c) · s, with A the frame before the
// locked joint and s the position of the end-effector in the frame after its rotation. Both
// are computed once per sample; each candidate then costs a 2-D rotation and a 3×3 product
// instead of a full forward kinematics.
void WorkspaceOccupancy::add_samples(std::int64_t N) {
  require(N >= 0, "samples: must be >= 0");
  const int n = robot_.n(), k = locked_;
  const int C = static_cast<int>(angles_.size());
  std::vector<double> cs(C), sn(C);
  for (int c = 0; c < C; ++c) cs[c] = std::cos(angles_[c]), sn[c] = std::sin(angles_[c]);
  const JointMask mask = 1u << k;
  std::vector<double> lq(n, 0.0);
  std::vector<std::int64_t> outside(C, 0);
#pragma omp parallel
  {
    std::vector<double> q(n);
    std::vector<std::int64_t> out_local(C, 0);
#pragma omp for schedule(static)
    for (std::int64_t m = 0; m < N; ++m) {
      sample_configuration(robot_, mask, lq.data(), seed_, samples_ + m, q.data());
      Eigen::Matrix3d R = robot_.base().linear();
      Eigen::Vector3d p = robot_.base().translation();
      for (int j = 0; j < k; ++j) {
        const double c = std::cos(q[j]), s = std::sin(q[j]);
        const Eigen::Vector3d x = R.col(0), y = R.col(1);
        R.col(0) = c * x + s * y;
        R.col(1) = c * y - s * x;
        p += R * robot_.after(j).translation();
        R = R * robot_.after(j).linear();
      }
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (int j = n - 1; j > k; --j) {
        v = robot_.after(j).translation() + robot_.after(j).linear() * v;
        const double c = std::cos(q[j]), s = std::sin(q[j]);
        v = Eigen::Vector3d(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
      }
      v = robot_.after(k).translation() + robot_.after(k).linear() * v;
      for (int c = 0; c < C; ++c) {
        const Eigen::Vector3d w(cs[c] * v.x() - sn[c] * v.y(), sn[c] * v.x() + cs[c] * v.y(), v.z());
        Index3 i;
        if (grid_.locate(p + R * w, i)) {
          // Only ever 0 → 1: the final marks do not depend on the order of the writes.
          __atomic_store_n(&marks_[c][grid_.flat(i)], std::uint8_t{1}, __ATOMIC_RELAXED);
        } else {
          ++out_local[c];
        }
      }
    }
#pragma omp critical
    for (int c = 0; c < C; ++c) outside[c] += out_local[c];
  }
  for (int c = 0; c < C; ++c) {
    outside_[c] += outside[c];
    std::int64_t cnt = 0;
    for (std::uint8_t b : marks_[c]) cnt += b;
    count_[c] = cnt;
  }
  samples_ += N;
}

std::vector<std::int64_t> WorkspaceOccupancy::occupied() const { return count_; }

}  // namespace freeswing
