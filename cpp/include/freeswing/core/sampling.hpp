#pragma once
// Monte Carlo configurations of the arm with some joints locked: joint i uniform in its limits,
// locked joints at their given angles. Sample k depends only on (seed, k), so any chunking or
// thread count gives the same samples.
#include <cstdint>

#include "freeswing/core/indices.hpp"

namespace freeswing {

// Writes configuration of sample index `k` (n doubles) to q.
void sample_configuration(const Robot& robot, JointMask locked, const double* locked_q,
                          std::uint64_t seed, std::uint64_t k, double* q);

// Samples first..first+N-1 into Q (N × n, row-major), in parallel.
void sample_configurations(const Robot& robot, JointMask locked, const double* locked_q,
                           std::uint64_t seed, std::uint64_t first, std::int64_t N, double* Q);

}  // namespace freeswing
