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
  marks_.assign(angles_.size(), std::vector<std::uint64_t>((grid_.size() + 63) / 64, 0));
  outside_.assign(angles_.size(), 0);
  count_.assign(angles_.size(), 0);
}

namespace {

// The end-effector of sample q with the locked joint k at any angle θ (docs/lock_angle.md,
// "Speed"): p(θ) = a + cos θ · b + sin θ · c, with A the frame before joint k and s the
// end-effector in the frame after its rotation, a = A.p + A.R·(0, 0, s_z), b = A.R·(s_x, s_y, 0),
// c = A.R·(−s_y, s_x, 0). Everything but the two products per axis is shared by all angles.
struct Factored {
  Eigen::Vector3d a, b, c;
};

Factored factor(const Robot& robot, int k, const double* q) {
  const int n = robot.n();
  Eigen::Matrix3d R = robot.base().linear();
  Eigen::Vector3d p = robot.base().translation();
  for (int j = 0; j < k; ++j) {
    const double c = std::cos(q[j]), s = std::sin(q[j]);
    const Eigen::Vector3d x = R.col(0), y = R.col(1);
    R.col(0) = c * x + s * y;
    R.col(1) = c * y - s * x;
    p += R * robot.after(j).translation();
    R = R * robot.after(j).linear();
  }
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int j = n - 1; j > k; --j) {
    v = robot.after(j).translation() + robot.after(j).linear() * v;
    const double c = std::cos(q[j]), s = std::sin(q[j]);
    v = Eigen::Vector3d(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
  }
  v = robot.after(k).translation() + robot.after(k).linear() * v;
  return {p + R.col(2) * v.z(), R.col(0) * v.x() + R.col(1) * v.y(), R.col(1) * v.x() - R.col(0) * v.y()};
}

}  // namespace

GridSpec WorkspaceOccupancy::common_grid(const Robot& robot, int locked,
                                         const std::vector<double>& angles, double cell,
                                         std::uint64_t seed, std::int64_t pilot) {
  require(std::isfinite(cell) && cell > 0, "cell: must be a positive length (m)");
  require(!angles.empty(), "angles: no candidate angles");
  require(locked >= 0 && locked < robot.n(), "failed_joint: out of range");
  const int n = robot.n();
  const JointMask mask = 1u << locked;
  const int C = static_cast<int>(angles.size());
  std::vector<double> cs(C), sn(C);
  for (int c = 0; c < C; ++c) cs[c] = std::cos(angles[c]), sn[c] = std::sin(angles[c]);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  // One pass over the pilot samples serves every angle (their healthy joints are the same).
#pragma omp parallel
  {
    Eigen::Vector3d tlo = Eigen::Vector3d::Constant(INFINITY), thi = -tlo;
    std::vector<double> q(n), lq(n, 0.0);
#pragma omp for schedule(static) nowait
    for (std::int64_t k = 0; k < pilot; ++k) {
      // A different stream from the volume samples (seed ^ const) so the pad is honest.
      sample_configuration(robot, mask, lq.data(), seed ^ 0xB0B5EEDull, k, q.data());
      const Factored f = factor(robot, locked, q.data());
      for (int c = 0; c < C; ++c) {
        const Eigen::Vector3d p = f.a + cs[c] * f.b + sn[c] * f.c;
        tlo = tlo.cwiseMin(p);
        thi = thi.cwiseMax(p);
      }
    }
#pragma omp critical
    {
      lo = lo.cwiseMin(tlo);
      hi = hi.cwiseMax(thi);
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
// end-effector position factors (factor() above): each candidate costs two products per axis and
// an integer cell lookup instead of a forward kinematics. The samples are taken in blocks, each
// block by one thread: first the factored terms of its samples, in cell units; then, candidate by
// candidate, the marks in that thread's own bit grids (a grid of a few kB stays in cache while
// its candidate runs through the block). No barrier and no atomic inside: blocks are handed out
// dynamically (a loaded machine's slow thread takes fewer), and the threads' grids are OR-ed at
// the end. Marks only go 0 → 1, so the result does not depend on the thread count or the order.
void WorkspaceOccupancy::add_samples(std::int64_t N) {
  require(N >= 0, "samples: must be >= 0");
  const int n = robot_.n(), k = locked_;
  const int C = static_cast<int>(angles_.size());
  std::vector<double> cs(C), sn(C);
  for (int c = 0; c < C; ++c) cs[c] = std::cos(angles_[c]), sn[c] = std::sin(angles_[c]);
  const JointMask mask = 1u << k;
  constexpr std::int64_t kBlock = 8192;  // 8192 × 9 doubles = 576 kB: within L2 with a grid
  const std::int64_t blocks = (N + kBlock - 1) / kBlock;
  const double inv = 1.0 / grid_.cell;
  const double sx = static_cast<double>(grid_.shape[0]), sy = static_cast<double>(grid_.shape[1]),
               sz = static_cast<double>(grid_.shape[2]);
  const std::int64_t stride_x = grid_.shape[1] * grid_.shape[2], stride_y = grid_.shape[2];
  const size_t words = marks_.empty() ? 0 : marks_[0].size();
  std::vector<std::int64_t> outside(C, 0);
#pragma omp parallel if (blocks > 1)
  {
    std::vector<double> q(n), lq(n, 0.0), T(9 * kBlock);
    std::vector<std::uint64_t> mine;  // this thread's bit grids, C × words, OR-ed into marks_ at the end
    std::vector<std::int64_t> out_local(C, 0);
    bool own = false;
#pragma omp for schedule(dynamic, 1) nowait
    for (std::int64_t blk = 0; blk < blocks; ++blk) {
      if (!own) mine.assign(words * C, 0), own = true;
      const std::int64_t m0 = blk * kBlock, nb = std::min(kBlock, N - m0);
      for (std::int64_t m = 0; m < nb; ++m) {
        sample_configuration(robot_, mask, lq.data(), seed_, samples_ + m0 + m, q.data());
        const Factored f = factor(robot_, k, q.data());
        for (int a = 0; a < 3; ++a) {  // in cell units from the origin, by axis (SoA)
          T[a * kBlock + m] = (f.a(a) - grid_.origin(a)) * inv;
          T[(3 + a) * kBlock + m] = f.b(a) * inv;
          T[(6 + a) * kBlock + m] = f.c(a) * inv;
        }
      }
      const double *ax = &T[0], *ay = &T[kBlock], *az = &T[2 * kBlock], *bx = &T[3 * kBlock],
                   *by = &T[4 * kBlock], *bz = &T[5 * kBlock], *cx = &T[6 * kBlock], *cy = &T[7 * kBlock],
                   *cz = &T[8 * kBlock];
      for (int c = 0; c < C; ++c) {
        std::uint64_t* bits = mine.data() + words * c;
        const double cc = cs[c], ss = sn[c];
        std::int64_t out = 0;
        for (std::int64_t m = 0; m < nb; ++m) {
          const double u = ax[m] + cc * bx[m] + ss * cx[m];
          const double v = ay[m] + cc * by[m] + ss * cy[m];
          const double w = az[m] + cc * bz[m] + ss * cz[m];
          if (!(u >= 0.0 && u < sx && v >= 0.0 && v < sy && w >= 0.0 && w < sz)) {  // also NaN
            ++out;
            continue;
          }
          const std::int64_t f = static_cast<std::int64_t>(u) * stride_x + static_cast<std::int64_t>(v) * stride_y +
                                 static_cast<std::int64_t>(w);
          bits[f >> 6] |= std::uint64_t{1} << (f & 63);
        }
        out_local[c] += out;
      }
    }
#pragma omp critical
    if (own) {
      for (int c = 0; c < C; ++c) {
        std::uint64_t* dst = marks_[c].data();
        const std::uint64_t* src = mine.data() + words * c;
        for (size_t w = 0; w < words; ++w) dst[w] |= src[w];
        outside[c] += out_local[c];
      }
    }
  }
  for (int c = 0; c < C; ++c) {
    outside_[c] += outside[c];
    std::int64_t cnt = 0;
    for (std::uint64_t w : marks_[c]) cnt += __builtin_popcountll(w);
    count_[c] = cnt;
  }
  samples_ += N;
}

std::vector<std::uint8_t> WorkspaceOccupancy::cells(int candidate) const {
  std::vector<std::uint8_t> out(static_cast<size_t>(grid_.size()));
  const auto& bits = marks_[candidate];
  for (std::int64_t f = 0; f < grid_.size(); ++f) out[f] = bits[f >> 6] >> (f & 63) & 1u;
  return out;
}

std::vector<std::int64_t> WorkspaceOccupancy::occupied() const { return count_; }

}  // namespace freeswing
