#include "freeswing/core/batch.hpp"

#include <cmath>
#include <string>

#include "freeswing/core/error.hpp"

namespace freeswing {

namespace {

// Below this many rows a batch runs on the calling thread: waking OpenMP's team costs more than
// the rows (about 1 us each), and on a busy machine a parallel region of one row waited for its
// descheduled workers for 15-30 ms (Robot.fk of one configuration took ~27 ms against ~1 us for
// joint_frames, which has no parallel region).
constexpr std::int64_t kParallelRows = 256;

}  // namespace

void check_batch(const Robot& robot, const double* Q, std::int64_t N, const char* argname) {
  const int n = robot.n();
  for (std::int64_t k = 0; k < N * n; ++k)
    if (!std::isfinite(Q[k]))
      throw InputError(std::string(argname) + ": contains NaN or Inf (row " +
                       std::to_string(k / n) + ", joint J" + std::to_string(k % n + 1) + ")");
}

void fk_batch(const Robot& robot, const double* Q, std::int64_t N, double* T) {
#pragma omp parallel for schedule(static) if (N >= kParallelRows)
  for (std::int64_t k = 0; k < N; ++k) {
    const Frame F = fk(robot, Q + k * robot.n());
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(T + 16 * k) = F.matrix();
  }
}

void positions_batch(const Robot& robot, const double* Q, std::int64_t N, double* P) {
#pragma omp parallel for schedule(static) if (N >= kParallelRows)
  for (std::int64_t k = 0; k < N; ++k) {
    const Eigen::Vector3d p = position(robot, Q + k * robot.n());
    P[3 * k] = p.x();
    P[3 * k + 1] = p.y();
    P[3 * k + 2] = p.z();
  }
}

void jacobian_batch(const Robot& robot, const double* Q, std::int64_t N, double* Jout) {
  const int n = robot.n();
#pragma omp parallel for schedule(static) if (N >= kParallelRows)
  for (std::int64_t k = 0; k < N; ++k) {
    JacobianMat J;
    jacobian(robot, Q + k * n, J);
    using RowMat = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>;
    Eigen::Map<RowMat>(Jout + 6 * n * k, 6, n) = J;
  }
}

void indices_batch(const Robot& robot, const double* Q, std::int64_t N, JointMask locked,
                   double char_length, double* w, double* kappa, double* smin) {
#pragma omp parallel for schedule(static) if (N >= kParallelRows)
  for (std::int64_t k = 0; k < N; ++k) {
    const DegradedIndices d = degraded_indices(robot, Q + k * robot.n(), locked, char_length);
    w[k] = d.manipulability;
    kappa[k] = d.condition_number;
    smin[k] = d.min_singular_value;
  }
}

}  // namespace freeswing
