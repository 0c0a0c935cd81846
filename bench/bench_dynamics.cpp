// Speed of the 2-DOF reduced model: closed form vs KDL::ChainDynParam on the same chain, the
// flight-style step (controller + RK4), and the real-time factor of a 1 ms simulation.
// Also counts heap allocations per KDL call (this binary replaces operator new/malloc).
#include <kdl/chaindynparam.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/dynamics/underactuated.hpp"

static std::atomic<long> g_allocs{0};
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace freeswing;
using Clock = std::chrono::steady_clock;

template <class F>
double ns_per(long N, F&& f) {
  const auto t0 = Clock::now();
  for (long i = 0; i < N; ++i) f(i);
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / N;
}

int main() {
  Robot r = Robot::from_file(std::string(FREESWING_DATA_DIR) + "/robots/ssrms_bupt.yaml");
  Eigen::VectorXd q(7);
  q << 114.46, 60, 90, 0, -75.09, -77.02, -160.61;
  q *= M_PI / 180;
  ReducedModel m(r, 1, q);
  volatile double sink = 0;
  const long N = 200000;

  Eigen::Matrix2d M;
  Eigen::Vector2d hg;
  const double t_closed = ns_per(N, [&](long i) {
    m.evaluate(q(0), q(1) + 1e-6 * i, 0.1, 0.2, M, hg);
    sink = sink + M(0, 1) + hg(1);
  });

  KDL::ChainDynParam dyn(m.kdl_chain(), KDL::Vector::Zero());
  KDL::JntArray jq(2), jd(2), c(2);
  KDL::JntSpaceInertiaMatrix H(2);
  jq(0) = q(0), jd(0) = 0.1, jd(1) = 0.2;
  dyn.JntToMass(jq, H);
  dyn.JntToCoriolis(jq, jd, c);
  g_allocs = 0;
  const double t_kdl = ns_per(N, [&](long i) {
    jq(1) = q(1) + 1e-6 * i;
    dyn.JntToMass(jq, H);
    dyn.JntToCoriolis(jq, jd, c);
    sink = sink + H(0, 1) + c(1);
  });
  const double kdl_allocs = double(g_allocs) / N;

  ReducedSim sim(m, 5.0, 1e-3);
  // A 0.1 rad move at 4°/s, 2°/s² (the reference arm's limits), then holding.
  PdActiveController pd{&m, PdGains{}, RampProfile::plan(q(0), 0, q(0) + 0.1, 0.0698, 0.0349), 5.0};
  long k_step = 0;
  ReducedState x;
  x << q(0), q(1), 0, 0, 0, 0;
  g_allocs = 0;
  const long steps = 1000000;  // 1000 s of simulated time at 1 ms
  const double t_step = ns_per(steps, [&](long) { sim.step(x, pd.torque(x, 1e-3 * double(k_step++ % 10000), false), false); });
  const double step_allocs = double(g_allocs) / steps;
  sink = sink + x(1);

  std::printf("2-DOF model, ssrms_bupt J2 failed (J1 active)\n");
  std::printf("  M + h, closed form          %8.1f ns/eval\n", t_closed);
  std::printf("  M + h, KDL ChainDynParam    %8.1f ns/eval  (%.2f heap allocations/eval)\n", t_kdl, kdl_allocs);
  std::printf("  closed form speed-up        %8.1f x\n", t_kdl / t_closed);
  std::printf("  PD + RK4 step (1 ms)        %8.1f ns/step  (%.3f heap allocations/step)\n", t_step, step_allocs);
  std::printf("  real-time factor            %8.0f x  (target >= 1000 x)\n", 1e6 / t_step);
  return sink == 12345.0;
}
