#pragma once
// Batched, parallel kinematics over N configurations stored row-major (N × n).
#include <cstdint>

#include "freeswing/core/indices.hpp"

namespace freeswing {

// Validates a batch (finite values); throws InputError naming `argname` and the first bad row.
void check_batch(const Robot& robot, const double* Q, std::int64_t N, const char* argname);

void fk_batch(const Robot& robot, const double* Q, std::int64_t N, double* T /* N×4×4 */);
void positions_batch(const Robot& robot, const double* Q, std::int64_t N, double* P /* N×3 */);
void jacobian_batch(const Robot& robot, const double* Q, std::int64_t N, double* J /* N×6×n */);
void indices_batch(const Robot& robot, const double* Q, std::int64_t N, JointMask locked,
                   double char_length, double* w, double* kappa, double* smin);

}  // namespace freeswing
