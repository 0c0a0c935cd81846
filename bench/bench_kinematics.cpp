// Fast kinematics kernels vs KDL's solvers on ssrms_bupt, one core; figures as ratios.
//   build/dev/bench_kinematics [robot.yaml]
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <random>

#include "freeswing/core/batch.hpp"
#include "freeswing/core/kinematics.hpp"

using namespace freeswing;
using Clock = std::chrono::steady_clock;

template <class F>
double ns_per(int reps, F&& f) {
  auto t0 = Clock::now();
  for (int i = 0; i < reps; ++i) f(i);
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / reps;
}

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(FREESWING_DATA_DIR) + "/robots/ssrms_bupt.yaml";
  Robot r = Robot::from_file(path);
  omp_set_num_threads(1);
  const int N = 20000;
  std::mt19937_64 g(1);
  std::vector<Eigen::VectorXd> Q(N, Eigen::VectorXd(r.n()));
  for (auto& q : Q)
    for (int i = 0; i < r.n(); ++i) q(i) = std::uniform_real_distribution<double>(-M_PI, M_PI)(g);
  volatile double sink = 0;
  KDL::ChainFkSolverPos_recursive kfk(r.chain());
  KDL::ChainJntToJacSolver kjac(r.chain());
  KDL::JntArray kq(r.n());
  KDL::Frame kf;
  KDL::Jacobian kJ(r.n());
  const double fk_fast = ns_per(N, [&](int i) { sink += fk(r, Q[i].data()).p.x(); });
  const double fk_kdl_ns = ns_per(N, [&](int i) { kq.data = Q[i]; kfk.JntToCart(kq, kf); sink += kf.p.x(); });
  JacobianMat J;
  const double jac_fast = ns_per(N, [&](int i) { jacobian(r, Q[i].data(), J); sink += J(0, 0); });
  const double jac_kdl_ns = ns_per(N, [&](int i) { kq.data = Q[i]; kjac.JntToJac(kq, kJ); sink += kJ(0, 0); });
  const double idx = ns_per(N, [&](int i) { sink += degraded_indices(r, Q[i].data(), 1u << 1).condition_number; });
  std::printf("robot %s, one core, %d configurations\n", r.name().c_str(), N);
  std::printf("fk        fast %7.1f ns   KDL %7.1f ns   speed-up %.1fx\n", fk_fast, fk_kdl_ns, fk_kdl_ns / fk_fast);
  std::printf("jacobian  fast %7.1f ns   KDL %7.1f ns   speed-up %.1fx\n", jac_fast, jac_kdl_ns, jac_kdl_ns / jac_fast);
  std::printf("degraded indices (Jacobian + SVD) %7.1f ns\n", idx);
  return sink == 12345.0;
}
