#include "freeswing/core/indices.hpp"

#include "freeswing/core/singular_values.hpp"
#include <limits>

namespace freeswing {

DegradedIndices degraded_indices(const JacobianMat& J, JointMask locked, double char_length) {
  JacobianMat Jf(6, 0);
  int m = 0;
  for (int i = 0; i < J.cols(); ++i)
    if (!(locked >> i & 1u)) ++m;
  Jf.resize(6, m);
  for (int i = 0, c = 0; i < J.cols(); ++i)
    if (!(locked >> i & 1u)) Jf.col(c++) = J.col(i);
  if (char_length > 0) Jf.topRows<3>() /= char_length;
  DegradedIndices out;
  const int r = std::min(6, m);
  if (r == 0) {
    out.condition_number = std::numeric_limits<double>::infinity();
    return out;
  }
  const SmallVec s = singular_values(Jf);
  double w = 1.0;
  for (int i = 0; i < r; ++i) w *= s(i);
  out.manipulability = w;
  out.min_singular_value = s(r - 1);
  out.condition_number =
      s(r - 1) > 0 ? s(0) / s(r - 1) : std::numeric_limits<double>::infinity();
  return out;
}

DegradedIndices degraded_indices(const Robot& robot, const double* q, JointMask locked,
                                 double char_length) {
  JacobianMat J;
  jacobian(robot, q, J);
  return degraded_indices(J, locked, char_length);
}

}  // namespace freeswing
