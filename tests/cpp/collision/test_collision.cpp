// The collision stage against independent geometry: distances from closed forms and brute-force
// minimisation (not FCL), contacts against distances, the motion bound against densely sampled
// link motion, the certified motion check against dense re-sampling, meshes against the box
// they describe, and the input errors.
#include <gtest/gtest.h>
#include <omp.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "test_helpers.hpp"

namespace freeswing {
namespace {

constexpr double kBoom = 0.2;  // ssrms_bupt capsule radius (L3, L4, L7)

const Robot& bupt() {
  static const Robot r = Robot::from_file(test::data("robots/ssrms_bupt.yaml"));
  return r;
}

// Each capsule's axis: the segment between joint frame origins i-1 and i, from the kinematics
// (not from the collision code).
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boom_axes(const Robot& r, const Eigen::VectorXd& q,
                                                                   std::vector<int>* bodies = nullptr) {
  std::vector<Frame> F(r.n() + 1);
  joint_frames(r, q.data(), F.data());
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  for (int i : {3, 4, 7}) {
    out.push_back({F[i - 1].p, F[i].p});
    if (bodies) bodies->push_back(i);
  }
  return out;
}

struct Box {
  Eigen::Matrix3d R;
  Eigen::Vector3d c, half;
};

double point_box(const Eigen::Vector3d& p, const Box& b) {
  const Eigen::Vector3d l = b.R.transpose() * (p - b.c);
  return (l - l.cwiseMax(-b.half).cwiseMin(b.half)).norm();
}

// min over t in [0, 1] of a convex function: a coarse grid, then golden sections.
template <class F>
double minimise01(F&& f) {
  int best = 0;
  double fb = INFINITY;
  for (int k = 0; k <= 400; ++k)
    if (const double v = f(k / 400.0); v < fb) fb = v, best = k;
  double a = std::max(0, best - 1) / 400.0, b = std::min(400, best + 1) / 400.0;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 80; ++it) {
    const double x1 = b - g * (b - a), x2 = a + g * (b - a);
    if (f(x1) < f(x2)) b = x2;
    else a = x1;
  }
  return std::min(fb, f(0.5 * (a + b)));
}

double segment_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box& box) {
  return minimise01([&](double t) { return point_box(a + t * (b - a), box); });
}

double point_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (a + t * (b - a) - p).norm();
}

Obstacle box_obstacle(const std::string& name, const Box& b) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = b.R;
  T.translation() = b.c;
  return {name, Shape::box(2 * b.half, T)};
}

Eigen::Matrix3d random_rotation(std::mt19937_64& g) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(g), n(g), n(g), n(g)).normalized().toRotationMatrix();
}

TEST(Collision, BoomDistancesMatchBruteForceGeometry) {
  const Robot& r = bupt();
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Box> boxes;
  std::vector<Obstacle> obs;
  for (int k = 0; k < 4; ++k) {
    Box b{random_rotation(g), 6 * Eigen::Vector3d(u(g), u(g), u(g)),
          Eigen::Vector3d(0.3 + std::abs(u(g)), 0.3 + std::abs(u(g)), 0.3 + std::abs(u(g)))};
    boxes.push_back(b);
    obs.push_back(box_obstacle("box" + std::to_string(k), b));
  }
  std::vector<std::pair<Eigen::Vector3d, double>> spheres;
  for (int k = 0; k < 3; ++k) {
    spheres.push_back({6 * Eigen::Vector3d(u(g), u(g), u(g)), 0.2 + std::abs(u(g))});
    obs.push_back({"ball" + std::to_string(k), Shape::sphere(spheres.back().second, spheres.back().first)});
  }
  CollisionSettings s;
  s.self = false;
  const CollisionWorld w(r, obs, s);
  CollisionQuery cq(w);
  int free = 0, hit = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::VectorXd q = test::random_q(r, g);
    std::vector<int> body;
    const auto axes = boom_axes(r, q, &body);
    double ref = INFINITY;
    std::vector<double> per_body(r.n() + 1, INFINITY);
    for (size_t i = 0; i < axes.size(); ++i) {
      const auto& [a, b] = axes[i];
      double d = INFINITY;
      for (const Box& bx : boxes) d = std::min(d, segment_box(a, b, bx) - kBoom);
      for (const auto& [c, rad] : spheres) d = std::min(d, point_segment(c, a, b) - kBoom - rad);
      per_body[body[i]] = std::max(d, 0.0);
      ref = std::min(ref, d);
    }
    Contact c;
    const bool collides = cq.collides(q.data(), &c);
    const double d = cq.distance(q.data());
    if (std::abs(ref) < 1e-7) continue;  // touching: either answer is right
    EXPECT_EQ(collides, ref < 0) << "trial " << trial << " ref " << ref;
    if (ref > 0) {
      ++free;
      EXPECT_NEAR(d, ref, 1e-6) << "trial " << trial;
      std::vector<double> env(r.n() + 1), pair;
      cq.clearances(q.data(), env.data(), pair.data());
      for (int i : body) EXPECT_NEAR(env[i], per_body[i], 1e-6) << "body " << i;
    } else {
      ++hit;
      EXPECT_EQ(d, 0.0);
      ASSERT_TRUE(c.valid());
      EXPECT_GE(c.obstacle, 0);
      EXPECT_TRUE(c.body == 3 || c.body == 4 || c.body == 7);
    }
  }
  EXPECT_GT(free, 20);
  EXPECT_GT(hit, 3);
}

TEST(Collision, ClearanceCountsNearMissesOnly) {
  const Robot& r = bupt();
  std::mt19937_64 g(12);
  const Box b{Eigen::Matrix3d::Identity(), Eigen::Vector3d(3, 2, 0), Eigen::Vector3d(0.5, 0.5, 3)};
  CollisionSettings s;
  s.self = false;
  s.clearance = 0.5;
  const CollisionWorld w(r, {box_obstacle("post", b)}, s);
  s.clearance = 0;
  const CollisionWorld w0(r, {box_obstacle("post", b)}, s);
  CollisionQuery cq(w), cq0(w0);
  int near = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::VectorXd q = test::random_q(r, g);
    double ref = INFINITY;
    for (const auto& [a, e] : boom_axes(r, q)) ref = std::min(ref, segment_box(a, e, b) - kBoom);
    if (std::abs(ref) < 1e-7 || std::abs(ref - 0.5) < 1e-7) continue;
    EXPECT_EQ(cq.collides(q.data()), ref < 0.5) << ref;
    EXPECT_EQ(cq0.collides(q.data()), ref < 0) << ref;
    near += ref > 0 && ref < 0.5;
  }
  EXPECT_GT(near, 0);
}

TEST(Collision, SelfContactsAreRealOverlaps) {
  const Robot& r = bupt();
  const CollisionWorld w(r, {});
  // Booms and end link: L3–L7 and L4–L7 (L5, L6 carry nothing but are not zero-length).
  ASSERT_EQ(w.self_pairs().size(), 2u);
  EXPECT_EQ(w.self_pairs()[0], std::make_pair(3, 7));
  EXPECT_EQ(w.self_pairs()[1], std::make_pair(4, 7));
  CollisionQuery cq(w);
  std::mt19937_64 g(13);
  int hits = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::VectorXd q = test::random_q(r, g);
    const auto ax = boom_axes(r, q);  // L3, L4, L7
    auto seg_seg = [](const auto& p, const auto& s) {  // convex in (t, u): nested minimisation
      return minimise01([&](double t) { return point_segment(p.first + t * (p.second - p.first), s.first, s.second); });
    };
    const double d37 = seg_seg(ax[0], ax[2]) - 2 * kBoom, d47 = seg_seg(ax[1], ax[2]) - 2 * kBoom;
    if (std::abs(d37) < 1e-6 || std::abs(d47) < 1e-6) continue;
    Contact c;
    const bool hit = cq.collides(q.data(), &c);
    EXPECT_EQ(hit, d37 < 0 || d47 < 0);
    if (hit) {
      ++hits;
      EXPECT_EQ(c.other, 7);
      EXPECT_TRUE((c.body == 3 && d37 < 0) || (c.body == 4 && d47 < 0));
      EXPECT_EQ(w.describe(c), "links L" + std::to_string(c.body) + " and L7");
    } else {
      EXPECT_NEAR(cq.distance(q.data()), std::min(d37, d47), 1e-6);
    }
  }
  EXPECT_GT(hits, 5);
}

TEST(Collision, AllowedPairsAndUnknownLinks) {
  const Robot& r = bupt();
  CollisionSettings s;
  s.allowed_pairs = {{"L7", "L3"}};
  const CollisionWorld w(r, {}, s);
  ASSERT_EQ(w.self_pairs().size(), 1u);
  EXPECT_EQ(w.self_pairs()[0], std::make_pair(4, 7));
  s.allowed_pairs.push_back({"L4", "L7"});
  EXPECT_FALSE(CollisionWorld(r, {}, s).active());
  s.allowed_pairs = {{"L1", "wrist"}};
  try {
    CollisionWorld bad(r, {}, s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("collision.allowed_pairs: unknown link 'wrist'"), std::string::npos) << e.what();
  }
}

// Any point of a body moves less than motion_bound along a straight joint-space segment:
// the capsules' surface points, tracked on a dense sampling of the motion.
TEST(Collision, MotionBoundHoldsOnDenseSampling) {
  const Robot& r = bupt();
  const CollisionWorld w(r, {});
  std::mt19937_64 g(14);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd qa = test::random_q(r, g);
    Eigen::VectorXd dq(r.n());
    for (int j = 0; j < r.n(); ++j) dq(j) = 0.6 * u(g);
    const Eigen::VectorXd qb = qa + dq;
    for (int body : {3, 4, 7}) {
      const Shape& sh = w.bodies()[body][0];
      // Points on the capsule surface, in the shape frame (axis z).
      std::vector<Eigen::Vector3d> pts;
      for (double z : {-0.5, 0.0, 0.5})
        for (int k = 0; k < 8; ++k)
          pts.push_back({sh.radius * std::cos(k * M_PI / 4), sh.radius * std::sin(k * M_PI / 4), z * sh.length});
      auto world_point = [&](const Eigen::VectorXd& q, const Eigen::Vector3d& p) {
        std::vector<Frame> F(r.n() + 1);
        joint_frames(r, q.data(), F.data());
        const Eigen::Matrix3d Rb = F[body - 1].R * Eigen::AngleAxisd(q(body - 1), Eigen::Vector3d::UnitZ()).toRotationMatrix();
        return Eigen::Vector3d(F[body - 1].p + Rb * (sh.pose * p));
      };
      double moved = 0;
      for (const auto& p : pts) {
        const Eigen::Vector3d p0 = world_point(qa, p);
        for (int k = 1; k <= 200; ++k) moved = std::max(moved, (world_point(qa + (k / 200.0) * dq, p) - p0).norm());
      }
      EXPECT_LE(moved, w.motion_bound(body, dq.data()) + 1e-9) << "trial " << trial << " body " << body;
    }
  }
}

// Seen from body a, no point of body b > a moves farther than relative_motion_bound(a, b): the
// capsule points of b tracked in a's frame on a dense sampling of the motion; and the bound
// ignores the joints up to a (they move both bodies together).
TEST(Collision, RelativeMotionBoundHoldsOnDenseSampling) {
  const Robot& r = bupt();
  const CollisionWorld w(r, {});
  std::mt19937_64 g(16);
  std::uniform_real_distribution<double> u(-1, 1);
  auto body_pose = [&](const Eigen::VectorXd& q, int body) {
    std::vector<Frame> F(r.n() + 1);
    joint_frames(r, q.data(), F.data());
    Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
    M.linear() = F[body - 1].R * Eigen::AngleAxisd(q(body - 1), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    M.translation() = F[body - 1].p;
    return M;
  };
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd qa = test::random_q(r, g);
    Eigen::VectorXd dq(r.n());
    for (int j = 0; j < r.n(); ++j) dq(j) = 0.6 * u(g);
    for (auto [a, b] : {std::pair{3, 7}, std::pair{4, 7}, std::pair{3, 4}}) {
      const Shape& sh = w.bodies()[b][0];
      double moved = 0;
      for (double z : {-0.5, 0.5})
        for (int k = 0; k < 8; ++k) {
          const Eigen::Vector3d p(sh.radius * std::cos(k * M_PI / 4), sh.radius * std::sin(k * M_PI / 4), z * sh.length);
          auto in_a = [&](const Eigen::VectorXd& q) { return Eigen::Vector3d(body_pose(q, a).inverse() * body_pose(q, b) * (sh.pose * p)); };
          const Eigen::Vector3d p0 = in_a(qa);
          for (int s = 1; s <= 200; ++s) moved = std::max(moved, (in_a(qa + (s / 200.0) * dq) - p0).norm());
        }
      EXPECT_LE(moved, w.relative_motion_bound(a, b, dq.data()) + 1e-9) << "trial " << trial;
      EXPECT_LE(w.relative_motion_bound(a, b, dq.data()), w.motion_bound(b, dq.data()) + 1e-12);
      Eigen::VectorXd only_before = Eigen::VectorXd::Zero(r.n());
      only_before.head(a) = dq.head(a);  // joints 1..a: the pair moves as one
      EXPECT_EQ(w.relative_motion_bound(a, b, only_before.data()), 0.0);
    }
  }
}

// The certified motion check against dense re-sampling: a certified motion has no colliding
// sample; a motion with one is refused, no later than the first colliding sample.
TEST(Collision, MotionCheckAgreesWithDenseResampling) {
  const Robot& r = bupt();
  std::vector<Obstacle> obs;
  for (int k = 0; k < 5; ++k) {
    Box b{Eigen::Matrix3d::Identity(), Eigen::Vector3d(-6 + 3 * k, 4, 0), Eigen::Vector3d(0.3, 0.3, 4)};
    obs.push_back(box_obstacle("strut" + std::to_string(k), b));
  }
  const CollisionWorld w(r, obs);
  CollisionQuery cq(w);
  std::mt19937_64 g(15);
  std::uniform_real_distribution<double> u(-1, 1);
  int certified = 0, refused = 0, compared = 0;
  for (int trial = 0; compared < 40 && trial < 400; ++trial) {
    const Eigen::VectorXd qa = test::random_q(r, g);
    if (cq.collides(qa.data())) continue;
    Eigen::VectorXd qb = qa;
    for (int j = 0; j < r.n(); ++j) qb(j) += 0.8 * u(g);
    if (cq.collides(qb.data())) continue;
    ++compared;
    const MotionCheck m = check_motion(w, {0.0, 1.0}, {qa, qb});
    double first_hit = INFINITY;
    constexpr int kDense = 4000;
    for (int k = 0; k <= kDense && std::isinf(first_hit); ++k)
      if (cq.collides(Eigen::VectorXd(qa + (double(k) / kDense) * (qb - qa)).data())) first_hit = double(k) / kDense;
    // The planners' variant (distances only as far as the certificate needs): the same verdict,
    // and a contact no later than the first colliding sample.
    CollisionQuery own(w);
    const MotionCheck c = check_motion(own, w, {0.0, 1.0}, {qa, qb}, true);
    EXPECT_EQ(c.ok, m.ok);
    if (!c.ok) EXPECT_LE(c.time, first_hit + 1e-12);
    if (m.ok) {
      ++certified;
      EXPECT_TRUE(std::isinf(first_hit)) << "certified, but the sample at t = " << first_hit << " collides";
    } else {
      ++refused;
      ASSERT_TRUE(m.contact.valid());
      // The earliest contact: not after the first colliding sample, and a real one (below).
      EXPECT_LE(m.time, first_hit + 1e-12);
      // The reported configuration touches (within the 1e-6 rad refinement).
      EXPECT_LT(cq.distance(m.q.data()), 1e-4);
    }
  }
  EXPECT_EQ(compared, 40);
  EXPECT_GT(certified, 3);
  EXPECT_GT(refused, 3);
}

// A deadline: no configuration's check begins after it; a check cut short is undecided
// (timed_out, no contact), never certified; one with time enough decides as without a deadline.
TEST(Collision, MotionCheckHonoursItsDeadline) {
  const Robot& r = bupt();
  Box b{Eigen::Matrix3d::Identity(), Eigen::Vector3d(2, 4, 0), Eigen::Vector3d(0.3, 0.3, 4)};
  const CollisionWorld w(r, {box_obstacle("strut", b)});
  CollisionQuery cq(w);
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1, 1);
  using Clock = std::chrono::steady_clock;
  int compared = 0, cut = 0;
  for (int trial = 0; compared < 30 && trial < 300; ++trial) {
    const Eigen::VectorXd qa = test::random_q(r, g);
    Eigen::VectorXd qb = qa;
    for (int j = 0; j < r.n(); ++j) qb(j) += 1.5 * u(g);
    if (cq.collides(qa.data()) || cq.collides(qb.data())) continue;
    ++compared;
    const MotionCheck full = check_motion(cq, w, {0.0, 1.0}, {qa, qb}, true);
    const MotionCheck past = check_motion(cq, w, {0.0, 1.0}, {qa, qb}, true, Clock::now());
    EXPECT_TRUE(past.timed_out && !past.ok && !past.contact.valid());
    EXPECT_EQ(past.checked, 0);  // refused before its distances
    const MotionCheck later = check_motion(cq, w, {0.0, 1.0}, {qa, qb}, true, Clock::now() + std::chrono::hours(1));
    EXPECT_EQ(later.ok, full.ok);
    EXPECT_FALSE(later.timed_out);
    EXPECT_EQ(later.checked, full.checked);
    // A deadline a few microseconds away: decided as the full check, or cut short; every check
    // that ran began before the deadline.
    const Clock::time_point soon = Clock::now() + std::chrono::microseconds(5 * (trial % 8));
    const MotionCheck m = check_motion(cq, w, {0.0, 1.0}, {qa, qb}, true, soon);
    if (m.timed_out) {
      ++cut;
      EXPECT_FALSE(m.ok);
      EXPECT_LE(m.checked, full.checked);
    } else {
      EXPECT_EQ(m.ok, full.ok);
    }
    if (m.checked > 0) EXPECT_LT(m.last_evaluation, soon);
  }
  EXPECT_EQ(compared, 30);
  EXPECT_GT(cut, 0);
}

TEST(Collision, ThinObstacleBetweenFreeSamplesIsFound) {
  const Robot& r = bupt();
  Eigen::VectorXd q0(7), q1;
  q0 << 0, 90, 30, 60, 0, 0, 0;
  q0 *= M_PI / 180;
  q1 = q0;
  q1(0) = 40 * M_PI / 180;
  const Eigen::VectorXd mid = 0.5 * (q0 + q1);
  const Eigen::Vector3d tip = fk(r, mid.data()).p;
  const Box b{Eigen::Matrix3d::Identity(), tip, Eigen::Vector3d::Constant(0.02)};
  CollisionSettings s;
  s.self = false;
  const CollisionWorld w(r, {box_obstacle("plate", b)}, s);
  CollisionQuery cq(w);
  ASSERT_FALSE(cq.collides(q0.data()));
  ASSERT_FALSE(cq.collides(q1.data()));
  const MotionCheck m = check_motion(w, {0.0, 10.0}, {q0, q1});
  EXPECT_FALSE(m.ok);
  EXPECT_GT(m.time, 0);
  EXPECT_LT(m.time, 10);
  EXPECT_EQ(w.describe(m.contact), "link L7 and obstacle 'plate'");
  const MotionCheck c = check_motion(cq, w, {0.0, 10.0}, {q0, q1}, true);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(w.describe(c.contact), "link L7 and obstacle 'plate'");
}

// A URDF arm with a box, a cylinder and a sphere: distances to a ball obstacle from closed forms.
TEST(Collision, UrdfPrimitivesAgainstClosedForms) {
  const std::string urdf = R"(<robot name="prims">
  <link name="base"/>
  <link name="a"><collision><origin xyz="0.5 0 0"/><geometry><box size="1.0 0.2 0.4"/></geometry></collision></link>
  <link name="b"><collision><origin xyz="0 0 0.5"/><geometry><cylinder radius="0.1" length="1.0"/></geometry></collision></link>
  <link name="c"><collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.15"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>)";
  const Robot r = Robot::from_urdf_string(urdf, "prims.urdf");
  ASSERT_EQ(r.n(), 3);
  const Eigen::Vector3d ball(1.2, 0.6, 0.8);
  const double rb = 0.25;
  CollisionSettings s;
  s.self = false;
  const CollisionWorld w(r, {{"ball", Shape::sphere(rb, ball)}}, s);
  CollisionQuery cq(w);
  std::mt19937_64 g(16);
  int checked = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const Eigen::VectorXd q = test::random_q(r, g);
    // The link frames from the URDF's own chain of transforms (not the loader's DH-like frames).
    auto rotz = [](double t) { return Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix(); };
    auto roty = [](double t) { return Eigen::AngleAxisd(t, Eigen::Vector3d::UnitY()).toRotationMatrix(); };
    Eigen::Isometry3d A = Eigen::Isometry3d::Identity(), B, C;
    A.linear() = rotz(q(0));
    B = A * Eigen::Translation3d(1, 0, 0);
    B.linear() = B.linear() * roty(q(1));
    C = B * Eigen::Translation3d(0, 0, 1);
    C.linear() = C.linear() * rotz(q(2));
    // Box: centre A*(0.5,0,0), half extents (0.5, 0.1, 0.2) in A's axes.
    const Box bx{A.linear(), A * Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0.5, 0.1, 0.2)};
    const double d_box = point_box(ball, bx) - rb;
    // Cylinder: axis B*(0,0,0)..B*(0,0,1), radius 0.1; distance from a point to a solid cylinder.
    const Eigen::Vector3d l = B.inverse() * ball;
    const double radial = std::max(0.0, std::hypot(l.x(), l.y()) - 0.1), axial = std::max({0.0, -l.z(), l.z() - 1.0});
    const double d_cyl = std::hypot(radial, axial) - rb;
    const double d_sph = (C * Eigen::Vector3d(0.3, 0, 0) - ball).norm() - 0.15 - rb;
    const double ref = std::min({d_box, d_cyl, d_sph});
    if (std::abs(ref) < 1e-6) continue;
    EXPECT_EQ(cq.collides(q.data()), ref < 0);
    if (ref > 0) {
      ++checked;
      std::vector<double> env(r.n() + 1), pair;
      cq.clearances(q.data(), env.data(), pair.data());
      EXPECT_NEAR(env[1], std::max(0.0, d_box), 1e-6);
      EXPECT_NEAR(env[2], std::max(0.0, d_cyl), 1e-6);
      EXPECT_NEAR(env[3], std::max(0.0, d_sph), 1e-6);
    }
  }
  EXPECT_GT(checked, 30);
}

// An STL cube as an obstacle: outside it, the same distances as the box it describes; it is a
// surface, so a point inside is not "in" it while the box primitive contains it.
TEST(Collision, MeshObstacleMatchesItsBox) {
  namespace fsys = std::filesystem;
  const fsys::path dir = fsys::temp_directory_path() / ("fs_collision_mesh_" + std::to_string(::getpid()));
  fsys::create_directories(dir);
  {
    std::ofstream f(dir / "cube.stl");
    const double v[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
    const int t[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                          {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    f << "solid cube\n";
    for (const auto& tr : t) {
      f << "facet normal 0 0 0\nouter loop\n";
      for (int k : tr) f << "vertex " << v[k][0] << " " << v[k][1] << " " << v[k][2] << "\n";
      f << "endloop\nendfacet\n";
    }
    f << "endsolid cube\n";
  }
  const std::string yaml =
      "- {name: module, mesh: {file: cube.stl, scale: [1.5, 0.5, 2.0], xyz: [4, 3, -1], rpy_deg: [0, 0, 30]}}\n"
      "- {name: same, box: {center: [4, 3, -1], size: [3, 1, 4], rpy_deg: [0, 0, 30]}}\n";
  const std::vector<Obstacle> both = obstacles_from_yaml(yaml, (dir / "scenario.yaml").string());
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].shape.kind, Shape::Kind::Mesh);
  EXPECT_EQ(both[0].shape.triangles.size(), 12u);
  CollisionSettings s;
  s.self = false;
  const Robot& r = bupt();
  const CollisionWorld wm(r, {both[0]}, s), wb(r, {both[1]}, s);
  CollisionQuery qm(wm), qb(wb);
  std::mt19937_64 g(17);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::VectorXd q = test::random_q(r, g);
    const double db = qb.distance(q.data());
    if (db < 1e-3) continue;
    ++checked;
    EXPECT_NEAR(qm.distance(q.data()), db, 1e-6);
  }
  EXPECT_GT(checked, 30);
  const Eigen::Vector3d inside(4, 3, -1);
  EXPECT_EQ(wb.obstacle_at(inside), 0);
  EXPECT_EQ(wm.obstacle_at(inside), -1);
  EXPECT_EQ(wb.obstacle_at(Eigen::Vector3d(4, 3, 1.5)), -1);
  fsys::remove_all(dir);
}

// The certificate's distances (clearances_at_least: lower bounds within rel_err, cut at a
// threshold) never exceed the exact distances, on an arm whose links are convex meshes (checked
// as hulls: swept-rectangle bounds before GJK) and non-convex meshes (triangle distances that
// start from the threshold), and agree with them to rel_err where below the threshold.
TEST(Collision, ThresholdedSelfDistancesAreLowerBounds) {
  namespace fsys = std::filesystem;
  const fsys::path dir = fsys::temp_directory_path() / ("fs_collision_links_" + std::to_string(::getpid()));
  fsys::create_directories(dir);
  auto write_boxes = [&](const std::string& name, const std::vector<std::array<double, 6>>& boxes) {
    std::ofstream f(dir / name);
    const int t[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                          {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    f << "solid s\n";
    for (const auto& b : boxes) {  // lo x y z, hi x y z
      const double v[8][3] = {{b[0], b[1], b[2]}, {b[3], b[1], b[2]}, {b[3], b[4], b[2]}, {b[0], b[4], b[2]},
                              {b[0], b[1], b[5]}, {b[3], b[1], b[5]}, {b[3], b[4], b[5]}, {b[0], b[4], b[5]}};
      for (const auto& tr : t) {
        f << "facet normal 0 0 0\nouter loop\n";
        for (int k : tr) f << "vertex " << v[k][0] << " " << v[k][1] << " " << v[k][2] << "\n";
        f << "endloop\nendfacet\n";
      }
    }
    f << "endsolid s\n";
  };
  // convex, and not the same shape twice (a bound that swapped the two would go unnoticed)
  write_boxes("bar.stl", {{{0, -0.05, -0.05, 0.5, 0.05, 0.05}}});
  write_boxes("slab.stl", {{{0.1, -0.02, -0.15, 0.45, 0.12, 0.02}}});
  write_boxes("post.stl", {{{0.2, -0.03, -0.03, 0.3, 0.03, 0.35}}});
  write_boxes("ell.stl", {{{0, -0.05, -0.05, 0.5, 0.05, 0.05}}, {{0.4, -0.05, 0.05, 0.5, 0.05, 0.3}}});  // not
  std::string urdf = "<robot name=\"links\"><link name=\"base\"/>";
  const char* mesh[5] = {"bar", "ell", "slab", "ell", "post"};
  for (int i = 0; i < 5; ++i)
    urdf += "<link name=\"l" + std::to_string(i) + "\"><collision><geometry><mesh filename=\"" + mesh[i] +
            ".stl\"/></geometry></collision></link>";
  for (int i = 0; i < 5; ++i)
    urdf += "<joint name=\"j" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"" +
            (i ? "l" + std::to_string(i - 1) : std::string("base")) + "\"/><child link=\"l" + std::to_string(i) +
            "\"/><origin xyz=\"" + (i ? "0.5" : "0") + " 0 0\"/><axis xyz=\"" + (i % 2 ? "0 1 0" : "0 0 1") +
            "\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>";
  urdf += "</robot>";
  const Robot r = Robot::from_urdf_string(urdf, (dir / "links.urdf").string());
  const CollisionWorld w(r, {});
  int convex = 0, meshes = 0;
  for (const auto& body : w.bodies())
    for (const Shape& sh : body) (sh.convex ? convex : meshes) += 1;
  ASSERT_EQ(convex, 3);
  ASSERT_EQ(meshes, 2);
  ASSERT_GE(w.self_pairs().size(), 6u);
  CollisionQuery cq(w);
  std::mt19937_64 g(21);
  std::uniform_real_distribution<double> u(0, 0.4);
  const size_t P = w.self_pairs().size();
  const int B = r.n() + 1;
  int below = 0, cut = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::VectorXd q = test::random_q(r, g);
    std::vector<double> env(B), pair(P), env_x(B), pair_x(P), enough_body(B, 0.0), enough_pair(P);
    for (double& e : enough_pair) e = u(g);
    cq.clearances(q.data(), env_x.data(), pair_x.data());
    cq.clearances_at_least(q.data(), env.data(), pair.data(), 0.05, enough_body.data(), enough_pair.data());
    for (size_t p = 0; p < P; ++p) {
      EXPECT_LE(pair[p], pair_x[p] + 1e-9) << "pair " << p << " at trial " << trial;
      if (pair[p] < enough_pair[p]) {  // a distance, not only "at least the threshold"
        ++below;
        EXPECT_GE(pair[p], pair_x[p] / 1.05 - 1e-9) << "pair " << w.self_pairs()[p].first << "-" << w.self_pairs()[p].second << " enough " << enough_pair[p];
      } else {
        ++cut;
      }
    }
  }
  EXPECT_GT(below, 100);
  EXPECT_GT(cut, 100);
  fsys::remove_all(dir);
}

TEST(Collision, ObstacleErrorsNameTheField) {
  auto message = [](const std::string& yaml) {
    try {
      obstacles_from_yaml(yaml, "/tmp/s.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("- {name: a, box: {center: [0, 0, 0], size: [1, 0, 1]}}").find("/tmp/s.yaml: field 'obstacles[0].box.size'"), std::string::npos);
  EXPECT_NE(message("- {name: a, sphere: {center: [0, 0], radius: 1}}").find("obstacles[0].sphere.center"), std::string::npos);
  EXPECT_NE(message("- {name: a, sphere: {center: [0, 0, 0], radius: 1}}\n- {name: a, sphere: {center: [1, 0, 0], radius: 1}}").find("obstacles[1].name"), std::string::npos);
  EXPECT_NE(message("- {name: a}").find("exactly one shape"), std::string::npos);
  EXPECT_NE(message("- {name: a, mesh: {file: none.stl}}").find("mesh file '/tmp/none.stl' does not exist"), std::string::npos);
  EXPECT_NE(message("- {name: a, cylinder: {center: [0, 0, 0], radius: 1, length: 1, axis: [0, 0, 0]}}").find("cylinder.axis"), std::string::npos);
  EXPECT_NE(message("- {name: a, box: {center: [0, 0, 0], size: [1, 1, 1], colour: red}}").find("obstacles[0].box.colour"), std::string::npos);
}

// Threads share the world, one query each: the same answers as one thread, in any order.
TEST(Collision, ParallelQueriesMatchSerial) {
  const Robot& r = bupt();
  std::vector<Obstacle> obs;
  for (int k = 0; k < 20; ++k)
    obs.push_back({"s" + std::to_string(k), Shape::sphere(0.5, Eigen::Vector3d(-8 + 0.8 * k, 3 * std::sin(k), 2 * std::cos(k)))});
  const CollisionWorld w(r, obs);
  std::mt19937_64 g(18);
  const int N = 2000;
  std::vector<Eigen::VectorXd> Q;
  for (int k = 0; k < N; ++k) Q.push_back(test::random_q(r, g));
  std::vector<double> serial(N), parallel(N);
  std::vector<int> sb(N), pb(N);
  {
    CollisionQuery cq(w);
    for (int k = 0; k < N; ++k) {
      Contact c;
      sb[k] = cq.collides(Q[k].data(), &c) ? c.body * 100 + c.obstacle : -1;
      serial[k] = cq.distance(Q[k].data());
    }
  }
#pragma omp parallel num_threads(2)
  {
    CollisionQuery cq(w);
#pragma omp for schedule(dynamic, 7)
    for (int k = N - 1; k >= 0; --k) {
      Contact c;
      pb[k] = cq.collides(Q[k].data(), &c) ? c.body * 100 + c.obstacle : -1;
      parallel[k] = cq.distance(Q[k].data());
    }
  }
  EXPECT_EQ(sb, pb);
  EXPECT_EQ(serial, parallel);
  int hits = 0;
  for (int b : sb) hits += b >= 0;
  EXPECT_GT(hits, 50);
  EXPECT_LT(hits, N - 50);
}

}  // namespace
}  // namespace freeswing
