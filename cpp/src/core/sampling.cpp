#include "freeswing/core/sampling.hpp"

#include "freeswing/core/parallel.hpp"

namespace freeswing {

void sample_configuration(const Robot& robot, JointMask locked, const double* locked_q,
                          std::uint64_t seed, std::uint64_t k, double* q) {
  SampleRng rng(seed, k);
  for (int i = 0; i < robot.n(); ++i) {
    const double u = rng.uniform();  // drawn for every joint so streams do not shift with locks
    const Joint& j = robot.joints()[i];
    q[i] = (locked >> i & 1u) ? locked_q[i] : j.lower + u * (j.upper - j.lower);
  }
}

void sample_configurations(const Robot& robot, JointMask locked, const double* locked_q,
                           std::uint64_t seed, std::uint64_t first, std::int64_t N, double* Q) {
#pragma omp parallel for schedule(static)
  for (std::int64_t k = 0; k < N; ++k)
    sample_configuration(robot, locked, locked_q, seed, first + k, Q + k * robot.n());
}

}  // namespace freeswing
