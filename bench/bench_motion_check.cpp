// What a joint-space planner's checks cost (docs/collision.md "Speed"): the state validity check
// (CollisionQuery::collides) and the motion check the ompl-joint planners use
// (check_motion(..., certify_only = true) on a straight segment between two free configurations)
// on ssrms_bupt beside the truss of paper_j2_truss and on a URDF arm (example-robot-data's Panda:
// its link meshes, 21 self pairs) beside a ball, self-collision on. CPU time of this thread
// (std::clock), so the other processes on a shared machine do not count.
//   build/dev/bench_motion_check [panda.urdf] [segments] [more.urdf ...]
#include <cstdio>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/robot.hpp"
#include "freeswing/core/units.hpp"

using namespace freeswing;

namespace {

double cpu() { return double(std::clock()) / CLOCKS_PER_SEC; }

void run(const char* name, const Robot& robot, const CollisionWorld& world, int segments, double step_deg) {
  CollisionQuery cq(world);
  std::mt19937_64 rng(1);
  const int n = robot.n();
  auto random_q = [&] {
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i)
      q(i) = std::uniform_real_distribution<double>(robot.joints()[i].lower, robot.joints()[i].upper)(rng);
    return q;
  };
  // Validity checks on random configurations.
  std::vector<Eigen::VectorXd> Q(4000);
  for (auto& q : Q) q = random_q();
  int hits = 0;
  double t0 = cpu();
  for (const auto& q : Q) hits += cq.collides(q.data());
  const double t_valid = (cpu() - t0) / Q.size();
  // Motion checks: from free configurations, a step of step_deg in a random direction (largest joint).
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> M;
  std::normal_distribution<double> g;
  for (const auto& q : Q) {
    if (static_cast<int>(M.size()) >= segments) break;
    if (cq.collides(q.data())) continue;
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d(i) = g(rng);
    d *= step_deg * kRadPerDeg / d.cwiseAbs().maxCoeff();
    Eigen::VectorXd b = q + d;
    for (int i = 0; i < n; ++i) b(i) = std::clamp(b(i), robot.joints()[i].lower, robot.joints()[i].upper);
    M.emplace_back(q, b);
  }
  int ok = 0;
  std::int64_t evals = 0;
  t0 = cpu();
  for (const auto& [a, b] : M) {
    const MotionCheck c = check_motion(cq, world, {0.0, 1.0}, {a, b}, true);
    ok += c.ok, evals += c.checked;
  }
  const double t_motion = (cpu() - t0) / M.size();
  t0 = cpu();
  for (const auto& [a, b] : M) check_motion(world, {0.0, 1.0}, {a, b});
  const double t_full = (cpu() - t0) / M.size();
  std::printf("%-22s %2zu self pairs  collides %7.1f us (%4.1f %% collide)  motion %4.0f deg: certify_only %8.1f us "
              "(%.1f distance evaluations, %d/%zu free), with closest approach %8.1f us\n",
              name, world.self_pairs().size(), t_valid * 1e6, 100.0 * hits / Q.size(), step_deg, t_motion * 1e6,
              double(evals) / M.size(), ok, M.size(), t_full * 1e6);
}

}  // namespace

int main(int argc, char** argv) {
  const int segments = argc > 2 ? std::atoi(argv[2]) : 200;
  const Robot bupt = Robot::from_file(std::string(FREESWING_DATA_DIR) + "/robots/ssrms_bupt.yaml");
  Eigen::Isometry3d truss = Eigen::Isometry3d::Identity();
  truss.translation() = Eigen::Vector3d(5.68, 1.25, -1.70);
  const CollisionWorld wb(bupt, {Obstacle{"truss", Shape::box({0.6, 0.6, 6.0}, truss)}});
  for (double step : {5.0, 30.0}) run("ssrms_bupt + truss", bupt, wb, segments, step);
  // URDF arms (argv[1], then argv[3...]: example-robot-data's Panda, xArm7), a ball 0.2 m beside
  // the hand at the Panda's ready pose (the same joint angles for every arm).
  for (int k = 1; k < argc; k += k == 1 ? 2 : 1) {
    const Robot arm = Robot::from_file(argv[k]);
    const double ready[7] = {0, -45 * kRadPerDeg, 0, -135 * kRadPerDeg, 0, 90 * kRadPerDeg, 45 * kRadPerDeg};
    const Eigen::Vector3d p = position(arm, ready);
    const CollisionWorld wp(arm, {Obstacle{"ball", Shape::sphere(0.06, p + Eigen::Vector3d(0, 0.2, 0))}});
    for (double step : {5.0, 30.0}) run((arm.name() + " + ball").c_str(), arm, wp, segments, step);
  }
  return 0;
}
