// Broadphase choices for the collision check of 7 capsules against 20 primitives (the case of
// bench/bench_collision.py, docs/collision.md "Speed"): ssrms_bupt with a 0.2 m capsule on every
// link against 8 boxes, 6 spheres and 6 capsules 4-12 m from the base, one thread. Every variant
// answers the same boolean per configuration (they are checked to agree):
//   freeswing     CollisionQuery::collides (FCL's dynamic AABB tree of the obstacles, one query
//                 per link; the links placed by freeswing's forward kinematics)
//   tree          the same tree queried directly (no freeswing overhead around it)
//   naive         FCL's NaiveCollisionManager (every obstacle's AABB, then narrowphase)
//   scan+AABB     a linear scan: the link's and the obstacle's AABBs, then fcl::collide
//   scan+sphere   a linear scan over bounding spheres (centre, radius precomputed), then fcl::collide
//   robot tree    the links in their own dynamic AABB tree, updated per configuration, tree vs tree
// The placement (forward kinematics, transforms, AABBs) is timed alone too; the variants after
// `freeswing` include it.
//   build/dev/bench_collision_broadphase [N]
#include <fcl/broadphase/broadphase_bruteforce.h>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/robot.hpp"

using namespace freeswing;

namespace {

constexpr double kR = 0.2;

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// ssrms_bupt with a capsule on every link (the packaged file has them on L3, L4 and L7).
Robot seven_capsule_arm() {
  std::string text = read(std::string(FREESWING_DATA_DIR) + "/robots/ssrms_bupt.yaml");
  text = std::regex_replace(text, std::regex(", collision: \\{radius: 0\\.2\\}"), "");
  text = std::regex_replace(text, std::regex("(inertia: \\[[^\\]]*\\])\\}"), "$1, collision: {radius: 0.2}}");
  const std::string path = "/tmp/bench_collision_broadphase_bupt7.yaml";
  std::ofstream(path) << text;
  return Robot::from_file(path);
}

struct Station {
  std::vector<Obstacle> obstacles;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geoms;
  std::vector<Eigen::Isometry3d> poses;
};

Station station(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  auto place = [&] {
    Eigen::Vector3d d(N(rng), N(rng), N(rng));
    return Eigen::Vector3d(d.normalized() * (4 + 8 * U(rng)));
  };
  Station s;
  for (int k = 0; k < 8; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = place();
    T.linear() = (Eigen::AngleAxisd(2 * M_PI * U(rng), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(2 * M_PI * U(rng), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(2 * M_PI * U(rng), Eigen::Vector3d::UnitX())).toRotationMatrix();
    const Eigen::Vector3d size(0.5 + 2.5 * U(rng), 0.5 + 2.5 * U(rng), 0.5 + 2.5 * U(rng));
    s.obstacles.push_back({"box" + std::to_string(k), Shape::box(size, T)});
    s.geoms.push_back(std::make_shared<fcl::Boxd>(size));
    s.poses.push_back(T);
  }
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d c = place();
    const double r = 0.3 + 1.2 * U(rng);
    s.obstacles.push_back({"tank" + std::to_string(k), Shape::sphere(r, c)});
    s.geoms.push_back(std::make_shared<fcl::Sphered>(r));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = c;
    s.poses.push_back(T);
  }
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d a = place();
    const Eigen::Vector3d b = a + 2 * Eigen::Vector3d(N(rng), N(rng), N(rng));
    const double r = 0.1 + 0.3 * U(rng);
    Shape c = Shape::capsule(a, b, r);
    s.obstacles.push_back({"strut" + std::to_string(k), c});
    s.geoms.push_back(std::make_shared<fcl::Capsuled>(r, (b - a).norm()));
    s.poses.push_back(c.pose);
  }
  return s;
}

// The 7 link capsules, placed per configuration from the joint frame origins.
struct Links {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obj;
  std::vector<Eigen::Vector3d> centre;
  std::vector<double> radius;  // bounding sphere
  std::vector<Frame> F;
  explicit Links(const Robot& r, const std::vector<double>& lengths) : F(r.n() + 1) {
    for (double L : lengths) {
      obj.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(kR, std::max(L, 1e-9))));
      centre.emplace_back(Eigen::Vector3d::Zero());
      radius.push_back(0.5 * L + kR);
    }
  }
  void place(const Robot& r, const double* q) {
    joint_frames(r, q, F.data());
    for (size_t i = 0; i < obj.size(); ++i) {
      const Eigen::Vector3d a = F[i].p, b = F[i + 1].p, d = b - a;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = 0.5 * (a + b);
      const double L = d.norm();
      if (L > 1e-12) T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d / L).toRotationMatrix();
      obj[i]->setTransform(T);
      obj[i]->computeAABB();
      centre[i] = T.translation();
    }
  }
};

long g_narrow = 0;              // narrowphase calls of the last variant
fcl::GJKSolverType g_solver = fcl::GST_LIBCCD;

bool narrow(const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b) {
  ++g_narrow;
  fcl::CollisionRequestd req;
  req.gjk_solver_type = g_solver;
  fcl::CollisionResultd res;
  return fcl::collide(a, b, req, res) > 0;
}

bool stop_at_first(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  if (narrow(a, b)) *static_cast<bool*>(data) = true;
  return *static_cast<bool*>(data);
}

// The tree's candidate pairs filtered by bounding spheres before the narrowphase.
struct SphereFilter {
  const Eigen::Vector3d* c;  // the link's sphere
  double r;
  const std::vector<Eigen::Vector3d>* oc;
  const std::vector<double>* orad;
  const std::vector<std::unique_ptr<fcl::CollisionObjectd>>* obst;
  bool hit = false;
};

bool sphere_then_narrow(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* f = static_cast<SphereFilter*>(data);
  fcl::CollisionObjectd* o = a->getUserData() ? a : b;
  const size_t j = reinterpret_cast<std::intptr_t>(o->getUserData()) - 1;
  const double rr = f->r + (*f->orad)[j];
  if (((*f->c) - (*f->oc)[j]).squaredNorm() > rr * rr) return false;
  if (narrow(a, b)) f->hit = true;
  return f->hit;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double best_of(int reps, const std::function<void()>& f) {
  double best = 1e300;
  for (int k = 0; k < reps; ++k) {
    const double t0 = now();
    f();
    best = std::min(best, now() - t0);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const int N = argc > 1 ? std::atoi(argv[1]) : 20000;
  const Robot robot = seven_capsule_arm();
  std::mt19937_64 rng(0);
  Station st = station(rng);
  CollisionSettings cs;
  cs.self = false;
  const CollisionWorld world(robot, st.obstacles, cs);
  std::vector<double> Q(size_t(N) * robot.n());
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < robot.n(); ++i) {
      std::uniform_real_distribution<double> u(robot.joints()[i].lower, robot.joints()[i].upper);
      Q[size_t(k) * robot.n() + i] = u(rng);
    }
  const double* q = Q.data();
  const int n = robot.n();

  std::vector<double> lengths;
  {
    std::vector<Frame> F(n + 1);
    joint_frames(robot, q, F.data());
    for (int i = 0; i < n; ++i) lengths.push_back((F[i + 1].p - F[i].p).norm());
  }
  Links links(robot, lengths);
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obst;
  std::vector<Eigen::Vector3d> oc;
  std::vector<double> orad;
  for (size_t k = 0; k < st.geoms.size(); ++k) {
    obst.push_back(std::make_unique<fcl::CollisionObjectd>(st.geoms[k], st.poses[k]));
    obst.back()->computeAABB();
    obst.back()->setUserData(reinterpret_cast<void*>(k + 1));
    st.geoms[k]->computeLocalAABB();
    oc.push_back(st.poses[k] * st.geoms[k]->aabb_center);
    orad.push_back(st.geoms[k]->aabb_radius);
  }
  fcl::DynamicAABBTreeCollisionManagerd tree;
  fcl::NaiveCollisionManagerd naive;
  for (auto& o : obst) tree.registerObject(o.get()), naive.registerObject(o.get());
  tree.setup(), naive.setup();
  fcl::DynamicAABBTreeCollisionManagerd robot_tree;
  for (auto& o : links.obj) o->setUserData(nullptr), robot_tree.registerObject(o.get());
  robot_tree.setup();

  std::vector<char> ref(N), hit(N);
  CollisionQuery cq(world);
  auto run_freeswing = [&] {
    for (int k = 0; k < N; ++k) ref[k] = cq.collides(q + size_t(k) * n);
  };
  auto run_place = [&] {
    for (int k = 0; k < N; ++k) links.place(robot, q + size_t(k) * n);
  };
  auto with_manager = [&](fcl::BroadPhaseCollisionManagerd& m) {
    return [&] {
      for (int k = 0; k < N; ++k) {
        links.place(robot, q + size_t(k) * n);
        bool h = false;
        for (auto& o : links.obj) {
          m.collide(o.get(), &h, stop_at_first);
          if (h) break;
        }
        hit[k] = h;
      }
    };
  };
  auto run_scan_aabb = [&] {
    for (int k = 0; k < N; ++k) {
      links.place(robot, q + size_t(k) * n);
      bool h = false;
      for (auto& l : links.obj) {
        for (auto& o : obst) {
          if (!l->getAABB().overlap(o->getAABB())) continue;
          if (narrow(l.get(), o.get())) { h = true; break; }
        }
        if (h) break;
      }
      hit[k] = h;
    }
  };
  auto run_tree_sphere = [&] {
    for (int k = 0; k < N; ++k) {
      links.place(robot, q + size_t(k) * n);
      SphereFilter f{nullptr, 0, &oc, &orad, &obst};
      for (size_t i = 0; i < links.obj.size() && !f.hit; ++i) {
        f.c = &links.centre[i], f.r = links.radius[i];
        tree.collide(links.obj[i].get(), &f, sphere_then_narrow);
      }
      hit[k] = f.hit;
    }
  };
  bool both = false;
  auto run_scan_sphere = [&] {
    for (int k = 0; k < N; ++k) {
      links.place(robot, q + size_t(k) * n);
      bool h = false;
      for (size_t i = 0; i < links.obj.size() && !h; ++i)
        for (size_t j = 0; j < obst.size(); ++j) {
          const double rr = links.radius[i] + orad[j];
          if ((links.centre[i] - oc[j]).squaredNorm() > rr * rr) continue;
          if (both && !links.obj[i]->getAABB().overlap(obst[j]->getAABB())) continue;
          if (narrow(links.obj[i].get(), obst[j].get())) { h = true; break; }
        }
      hit[k] = h;
    }
  };
  auto run_robot_tree = [&] {
    for (int k = 0; k < N; ++k) {
      links.place(robot, q + size_t(k) * n);
      robot_tree.update();
      bool h = false;
      robot_tree.collide(&tree, &h, stop_at_first);
      hit[k] = h;
    }
  };

  const int reps = 5;
  const double t_fs = best_of(reps, run_freeswing);
  long colliding = 0;
  for (char c : ref) colliding += c;
  std::printf("N = %d configurations, 7 capsules vs 20 primitives, 1 thread; %.1f%% collide\n", N,
              100.0 * colliding / N);
  std::printf("  %-22s %7.2f us/config\n", "freeswing", t_fs / N * 1e6);
  std::printf("  %-22s %7.2f us/config (forward kinematics, 7 transforms and AABBs)\n", "placement",
              best_of(reps, run_place) / N * 1e6);
  auto report = [&](const char* name, const std::function<void()>& f) {
    const double t = best_of(reps, f);
    g_narrow = 0;
    f();
    int differ = 0;
    for (int k = 0; k < N; ++k) differ += hit[k] != ref[k];
    std::printf("  %-22s %7.2f us/config  (%.2fx freeswing; %.2f narrowphase calls/config; %d answers differ)\n",
                name, t / N * 1e6, t_fs / t, double(g_narrow) / N, differ);
  };
  report("tree", with_manager(tree));
  report("naive", with_manager(naive));
  report("scan+AABB", run_scan_aabb);
  report("scan+sphere", run_scan_sphere);
  report("robot tree", run_robot_tree);
  both = true;
  report("scan+sphere+AABB", run_scan_sphere);
  report("tree+sphere", run_tree_sphere);
  g_solver = fcl::GST_INDEP;
  report("tree, GJK indep", with_manager(tree));
  report("scan+sphere+AABB, indep", run_scan_sphere);
  return 0;
}
