// The time-optimal law (time_optimal.hpp) on a 1000-point path of a 7-joint arm (ssrms_bupt, J2
// locked, every healthy joint moving along a smooth curve): the law alone (speed and acceleration
// rows), the law with torque rows (limits from the inverse dynamics at every point: KDL), and
// the rows' construction itself. Target: the law <= 5 ms. Prints the load and CPU times.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include <stdlib.h>

#include "freeswing/core/joint_limits.hpp"
#include "freeswing/trajectory/time_optimal.hpp"

using namespace freeswing;

int main() {
  const Robot r = Robot::from_file(std::string(FREESWING_DATA_DIR) + "/robots/ssrms_bupt.yaml");
  const int N = 1000, n = 7, locked = 1;
  std::vector<double> s(N);
  Eigen::MatrixXd q(n, N), dq(n, N), ddq(n, N);
  for (int i = 0; i < N; ++i) {
    s[i] = 2.0 * i / (N - 1);
    for (int j = 0; j < n; ++j) {
      const double w = 0.7 + 0.3 * j, ph = 0.5 * j;
      q(j, i) = 0.4 * std::sin(w * s[i] + ph), dq(j, i) = 0.4 * w * std::cos(w * s[i] + ph);
      ddq(j, i) = -0.4 * w * w * std::sin(w * s[i] + ph);
    }
    q(locked, i) = 92 * M_PI / 180, dq(locked, i) = ddq(locked, i) = 0;
  }
  MotionLimits L = motion_limits(r);
  MotionLimits LT = L;
  LT.torque = Eigen::VectorXd::Constant(n, 5.0);  // N m: binding on this arm
  LockedArm arm(r, locked, q(locked, 0));
  double loads[3];
  getloadavg(loads, 3);
  std::printf("load average %.1f; 1000 grid points, 7 joints (6 healthy)\n", loads[0]);
  using clk = std::chrono::steady_clock;
  auto bench = [&](const char* name, auto&& f) {
    const int reps = 50;
    double best = INFINITY, dur = 0;
    const std::clock_t c0 = std::clock();
    for (int k = 0; k < reps; ++k) {
      const auto t0 = clk::now();
      dur = f();
      best = std::min(best, std::chrono::duration<double>(clk::now() - t0).count());
    }
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC / reps;
    std::printf("%-44s best wall %.3f ms, mean CPU %.3f ms (law duration %.3f s)\n", name, best * 1e3, cpu * 1e3, dur);
  };
  const PathLimits P = joint_path_limits(s, q, dq, ddq, L, locked, nullptr);
  const PathLimits PT = joint_path_limits(s, q, dq, ddq, LT, locked, &arm);
  bench("law: speed + acceleration rows", [&] { return time_optimal_law(P).duration; });
  bench("law: speed + acceleration + torque rows", [&] { return time_optimal_law(PT).duration; });
  bench("rows with torque (KDL dynamics per point)", [&] {
    return joint_path_limits(s, q, dq, ddq, LT, locked, &arm).x_max[1];
  });
  return 0;
}
