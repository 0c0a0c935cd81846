// Grid A* speed and search memory (the README's targets): the paper's 22 × 22 × 21 m box at 0.5 m
// (~81 000 cells, target ≤ 20 ms) and at 0.1 m (~10 M cells, target ≤ 5 s and ≤ 16 B/cell), on a
// synthetic IKPI map (spherical-shell workspace, smooth field, low slab with one window; the same
// field as tests/python/plan_maps.py); rows "/none": a goal in a sealed pocket (no path, the
// search exhausts the reachable set). Each row in both geometries of the same run: "cons" (the
// default: a diagonal move needs the cells beside its edge/corner passable) and "cut" (the paper's
// corner cutting). Usage: bench_astar [--quick]
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "freeswing/planning/planner.hpp"

using namespace freeswing;

static std::vector<float> shell_field(const GridSpec& g) {
  std::vector<float> u(g.size());
  for (std::int64_t ix = 0; ix < g.shape[0]; ++ix)
    for (std::int64_t iy = 0; iy < g.shape[1]; ++iy)
      for (std::int64_t iz = 0; iz < g.shape[2]; ++iz) {
        const Eigen::Vector3d p = g.center({ix, iy, iz});
        const double x = p.x(), y = p.y(), z = p.z(), rho = p.norm();
        double v = 1.9 + 0.9 * std::sin(x / 2.3) * std::cos(y / 3.1) * std::cos(z / 2.7);
        if (std::fabs(x) <= 1.0 && !(std::fabs(y + 6.0) <= 1.5 && std::fabs(z) <= 2.0)) v = 0.8;
        if (rho < 3.0 || rho > 10.5) v = std::numeric_limits<double>::quiet_NaN();
        u[g.flat(ix, iy, iz)] = static_cast<float>(v);
      }
  return u;
}

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const Eigen::Vector3d lo(-11, -11, -10.5), hi(11, 11, 10.5);
  PlanRequest q;
  q.start = {-6.0, 3.0, 0.3};
  q.goal = {4.5, 2.4, 0.3};
  std::printf("%-6s %-5s %-16s %10s %7s %10s %10s %9s %10s %8s\n", "cell", "geom", "planner", "cells", "reps", "median_ms",
              "expansions", "ns/exp", "B/cell", "length");
  for (double cell : {0.5, 0.1}) {
    if (quick && cell < 0.5) continue;
    const GridSpec g = GridSpec::covering(lo, hi, cell);
    std::vector<float> u = shell_field(g);
    // A sealed pocket around a second goal: its search must exhaust every cell reachable from the
    // start (the worst case, no path).
    const Eigen::Vector3d pocket(8.0, -2.0, 0.3);
    Index3 pc;
    g.locate(pocket, pc);
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz)
          if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) == 2)
            u[g.flat(pc[0] + dx, pc[1] + dy, pc[2] + dz)] = std::numeric_limits<float>::quiet_NaN();
    const PlanMap map{g, u.data()};
    for (const char* name : {"astar", "astar-ikpi", "astar/none", "astar-ikpi/none"})
    for (bool cut : {false, true}) {
      q.corner_cutting = cut;
      const std::string full(name);
      const bool none = full.find("/none") != std::string::npos;
      q.goal = none ? pocket : Eigen::Vector3d(4.5, 2.4, 0.3);
      const std::string planner = full.substr(0, full.find('/'));
      const int reps = cell >= 0.5 ? 21 : (none ? 1 : 3);
      std::vector<double> t;
      PlanResult res;
      for (int k = 0; k < reps; ++k) {
        res = plan(planner, map, q);
        t.push_back(res.time_s);
      }
      std::sort(t.begin(), t.end());
      const double med = t[t.size() / 2];
      std::printf("%-6.2f %-5s %-16s %10lld %7d %10.2f %10lld %9.1f %10.2f %8.2f\n", cell, cut ? "cut" : "cons", name,
                  static_cast<long long>(g.size()), reps, 1e3 * med, static_cast<long long>(res.expansions),
                  1e9 * med / std::max<std::int64_t>(1, res.expansions), res.state_bytes_per_cell, res.found ? res.length_m : 0.0);
    }
  }
  return 0;
}
