// DWWIKP map benchmarks on the reference arm, J2 locked at 92° (docs/method.md §6; the README's targets):
//   monte-carlo   200 000 samples, IKPI, 0.5 m cells, default box       target ≤ 0.3 s
//   fixed-attitude the paper's 22 × 22 × 21 m box at 0.5 m (81 312 cells) target ≤ 5 s, 2 cores
// Each is timed with 1 thread and with all threads (best of 3); the 1-thread run is the baseline.
//   fixed-attitude-branch vs fixed-attitude, the same default box (0.5 m), start at the paper's
//                  locked configuration; the ratio is what the branch continuation costs
//   build/dev/bench_dwwikp [monte-carlo|fixed-attitude|branch|all]
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "freeswing/dwwikp/dwwikp.hpp"
#include "freeswing/core/parallel.hpp"

using namespace freeswing;

namespace {

double best_of_3(const Robot& r, const Eigen::Matrix3d& R, const MapOptions& o, DwwikpMap& m) {
  double best = 1e300;
  for (int i = 0; i < 3; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    m = build_dwwikp(r, 1, 92 * M_PI / 180, R, o);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

double run(const Robot& r, const Eigen::Matrix3d& R, const MapOptions& o, const char* what, double target) {
  const int all = omp_get_num_procs();
  DwwikpMap m;
  set_num_threads(1);
  const double t1 = best_of_3(r, R, o, m);
  set_num_threads(all);
  const double tn = best_of_3(r, R, o, m);
  std::printf("%-15s %s\n", map_mode_name(o.mode), what);
  std::printf("  grid %lld x %lld x %lld = %lld cells, reachable %lld, samples %lld\n",
              (long long)m.grid.shape[0], (long long)m.grid.shape[1], (long long)m.grid.shape[2],
              (long long)m.grid.size(), (long long)m.reachable_cells(), (long long)m.samples);
  std::printf("  1 thread %.3f s, %d threads %.3f s (speed-up %.2fx), target %.2f s: %s\n", t1, all, tn,
              t1 / tn, target, tn <= target ? "met" : "MISSED");
  return tn;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string which = argc > 1 ? argv[1] : "all";
  Robot r = Robot::from_file(std::string(FREESWING_DATA_DIR) + "/robots/ssrms_bupt.yaml");
  const double qd[7] = {114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61};
  double q[7];
  for (int i = 0; i < 7; ++i) q[i] = qd[i] * M_PI / 180;
  const Eigen::Matrix3d R = fk(r, q).R;  // attitude at failure (the paper's locked configuration)
  if (which == "all" || which == "monte-carlo") {
    MapOptions o;
    o.mode = MapMode::MonteCarlo;
    o.samples = 200000;
    run(r, R, o, "200 000 samples, ranges from the samples, default box", 0.3);
  }
  if (which == "all" || which == "fixed-attitude") {
    MapOptions o;
    o.mode = MapMode::FixedAttitude;
    o.has_box = true;
    o.box_lo = Eigen::Vector3d(-11, -11, -10);
    o.box_hi = Eigen::Vector3d(11, 11, 11);
    o.samples = 200000;  // for the normalization ranges
    try {
      run(r, R, o, "22 x 22 x 21 m box, 0.5 m cells, ranges from 200 000 samples", 5.0);
    } catch (const std::exception& e) {
      std::printf("fixed-attitude  not run: %s\n", e.what());
    }
  }
  if (which == "all" || which == "branch") {
    MapOptions o;
    o.samples = 200000;
    o.mode = MapMode::FixedAttitude;
    const double tf = run(r, R, o, "default box, 0.5 m cells, ranges from 200 000 samples", 5.0);
    o.mode = MapMode::FixedAttitudeBranch;
    o.branch_start = Eigen::Map<Eigen::VectorXd>(q, 7);
    const double tb = run(r, R, o, "the same, branch from the paper's locked configuration", 5.0);
    std::printf("  branch / fixed-attitude (all threads): %.2fx\n", tb / tf);
  }
}
