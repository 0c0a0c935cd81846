// µs per all-solutions IK solve (one core) for each failed joint of ssrms_bupt, against KDL's
// ChainIkSolverPos_LMA (one solution, random seed) on the same reduced 6-joint chain and poses.
//   bench_ik [trials=2000] [robot.yaml] [lock=all (1-based: one lock only, e.g. under callgrind)]
//            [all_turns=1 (0: one 2π copy per joint)] [kdl=1 (0: skip KDL, e.g. under perf)]
#include <kdl/chainiksolverpos_lma.hpp>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <random>
#include <string>

#include "freeswing/ik/ik.hpp"
#include "freeswing/core/parallel.hpp"

using namespace freeswing;
using Clock = std::chrono::steady_clock;

static KDL::Frame kdl_frame(const Frame& F) {
  KDL::Frame k;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k.M(i, j) = F.R(i, j);
    k.p(i) = F.p(i);
  }
  return k;
}

static KDL::Chain kdl_chain(const ReducedChain& c) {
  KDL::Chain ch;
  ch.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), kdl_frame(c.A[0])));
  for (int i = 0; i < c.m; ++i)
    ch.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), kdl_frame(c.A[i + 1])));
  return ch;
}

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::stoi(argv[1]) : 2000;
  const std::string path =
      argc > 2 ? argv[2] : std::string(FREESWING_DATA_DIR) + "/robots/ssrms_bupt.yaml";
  set_num_threads(1);
  Robot r = Robot::from_file(path);
  std::printf("robot %s, %d poses per joint, one thread\n", r.name().c_str(), trials);
  std::printf("%-5s %-12s %10s %10s %8s %12s %9s %12s\n", "lock", "method", "us/solve", "CPU us", "sols",
              "KDL-LMA us", "LMA ok%", "ratio ours/LMA");
  const int only = argc > 3 ? std::stoi(argv[3]) - 1 : -1;
  IkOptions opt;
  opt.all_turns = argc > 4 ? std::stoi(argv[4]) != 0 : true;
  const bool with_kdl = argc > 5 ? std::stoi(argv[5]) != 0 : true;
  for (int j = 0; j < r.n(); ++j) {
    if (only >= 0 && j != only) continue;
    std::mt19937_64 g(42 + j);
    std::vector<Frame> T(trials);
    const double angle = 0.4;  // one lock angle, as in a workspace map
    Eigen::VectorXd q(r.n());
    for (int t = 0; t < trials; ++t) {
      for (int i = 0; i < r.n(); ++i)
        q(i) = std::uniform_real_distribution<double>(r.joints()[i].lower, r.joints()[i].upper)(g);
      q(j) = angle;
      T[t] = fk(r, q.data());
    }
    LockedIk plan(r, j, angle, opt);
    std::vector<double> out;
    out.reserve(1 << 16);
    long sols = 0;
    const std::clock_t c0 = std::clock();
    const auto t0 = Clock::now();
    for (int t = 0; t < trials; ++t) {
      out.clear();
      sols += plan.solve_append(T[t], out);
    }
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / trials;
    // CPU time as well: on a shared machine the wall time includes the other processes
    const double us_cpu = 1e6 * double(std::clock() - c0) / CLOCKS_PER_SEC / trials;

    const ReducedChain c = reduce_chain(r, j, angle);
    KDL::Chain ch = kdl_chain(c);
    KDL::ChainIkSolverPos_LMA lma(ch);
    KDL::JntArray seed(6), res(6);
    std::uniform_real_distribution<double> U(-M_PI, M_PI);
    int ok = 0;
    const auto t1 = Clock::now();
    for (int t = 0; t < trials && with_kdl; ++t) {
      for (int i = 0; i < 6; ++i) seed(i) = U(g);
      if (lma.CartToJnt(seed, kdl_frame(T[t]), res) >= 0) ++ok;
    }
    const double us_lma =
        std::chrono::duration<double, std::micro>(Clock::now() - t1).count() / trials;
    std::printf("J%-4d %-12s %10.2f %10.2f %8.2f %12.2f %9.1f %12.2f\n", j + 1,
                ik_method_name(plan.method()), us, us_cpu, double(sols) / trials, us_lma,
                100.0 * ok / trials, us / us_lma);
  }
  return 0;
}
