#include "freeswing/core/arm_scale.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/robot.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

double arm_reach(const Robot& robot) {
  const std::vector<double> q(robot.n(), 0.0);
  std::vector<Frame> F(robot.n() + 1);
  joint_frames(robot, q.data(), F.data());
  double L = 0;
  for (int i = 1; i <= robot.n(); ++i) L += (F[i].p - F[i - 1].p).norm();
  return L;
}

double default_cell(double reach) {
  const double c = reach / 25.0;
  if (!(c > 0) || !std::isfinite(c)) return 0.5;  // a degenerate arm: any positive cell
  const double p = std::pow(10.0, std::floor(std::log10(c)) - 1);  // two significant digits
  return std::max(p, std::round(c / p) * p);
}

std::int64_t default_lock_samples(std::int64_t grid_cells) {
  const std::int64_t n = (std::max<std::int64_t>(1, grid_cells) * 10 + 2) / 3;  // ⌈10·cells / 3⌉
  return std::max<std::int64_t>(10000, (n + 9999) / 10000 * 10000);
}

double default_branch_max_step(double cell, double reach) {
  const double deg = kRadPerDeg;
  const double rel = reach > 0 ? cell / reach : 0.0;
  return std::clamp(25.0 * deg * 25.2 * rel, 2.0 * deg, 45.0 * deg);
}

double default_branch_start_step(double reach) { return reach > 0 ? reach / 600.0 : 0.02; }

}  // namespace freeswing
