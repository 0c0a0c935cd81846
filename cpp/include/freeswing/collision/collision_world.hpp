#pragma once
// Collision checking of the arm against its obstacles and itself, with FCL (docs/collision.md).
//
//   CollisionWorld  the immutable part: the robot's body shapes, the obstacles (in FCL's dynamic
//                   AABB tree broadphase, built once), the self-collision pairs (non-adjacent
//                   bodies minus the allowed ones) and the clearance. Shared by all threads.
//   CollisionQuery  one per thread: the robot bodies placed at a configuration.
//
// A configuration "collides" when some robot body is closer than `clearance` to an obstacle or
// to a body it is checked against (clearance 0: the shapes overlap or touch). Results and the
// reported pair are deterministic (fixed checking order).
#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "freeswing/collision/shapes.hpp"
#include "freeswing/core/robot.hpp"

namespace freeswing {

struct Obstacle {
  std::string name;
  Shape shape;  // pose in the base frame
};

struct CollisionSettings {
  bool self = true;  // check non-adjacent robot bodies against each other
  // Further body pairs never checked (link names as CollisionWorld::body_index takes them).
  std::vector<std::pair<std::string, std::string>> allowed_pairs;
  double clearance = 0.0;  // m
  // The MoveIt way of allowing link pairs (docs/collision.md): an SRDF's <disable_collisions>
  // (robot: {srdf: …}); without one, for a URDF arm, a matrix sampled as MoveIt's setup
  // assistant does over `matrix_samples` configurations (0: none, only adjacent links), cached.
  std::string srdf;
  int matrix_samples = 10000;
  // Load the robot's shapes even when nothing is checked (to draw them).
  bool load_shapes = false;
};

// A link pair never checked, and why: "adjacent", "default" (in collision at the zero
// configuration), "always" (in >= 95 % of the samples), "never" (in none of them), "srdf: <its
// reason>", "user" (collision.allowed_pairs).
struct AllowedPair {
  std::string link1, link2, reason;
};

// What a check found: robot body `body` against obstacle `obstacle` or robot body `other`.
struct Contact {
  int body = -1;
  int obstacle = -1;
  int other = -1;
  double distance = INFINITY;  // m; <= 0 when the shapes overlap
  bool valid() const { return body >= 0; }
};

class CollisionWorld {
 public:
  CollisionWorld(const Robot& robot, std::vector<Obstacle> obstacles, const CollisionSettings& s = {});
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  const Robot& robot() const { return robot_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  const std::vector<std::pair<int, int>>& self_pairs() const { return self_pairs_; }
  // The allowed link pairs (URDF link names) between bodies, with their reasons, sorted.
  const std::vector<AllowedPair>& allowed_pairs() const { return allowed_; }
  // Where the sampled matrix came from: "srdf", "sampled", "cache" or "" (none).
  const std::string& matrix_source() const { return matrix_source_; }
  // Penetration depth (m, >= 0) of a contact between two shapes at q (0 when they only touch or
  // are apart): FCL's contact of the pair's deepest shapes.
  double penetration_depth(const double* q, const Contact& c) const;
  double clearance() const { return clearance_; }
  // True when there is anything to check (robot shapes, and obstacles or self pairs).
  bool active() const { return active_; }
  // "link L3 and obstacle 'truss'", "links L1 and L4".
  std::string describe(const Contact& c) const;
  const std::string& body_name(int body) const;
  // Body 0 is the base (fixed), body i (1..n) the link joint i moves. Its shapes are posed in
  // the frame just after Rz(q_i) (the base's in the base frame); names "L0".."Ln" or the URDF's.
  const std::vector<std::vector<Shape>>& bodies() const { return bodies_; }
  // The URDF link each of those shapes belongs to (the body's name for DH robots).
  const std::vector<std::vector<std::string>>& shape_links() const { return shape_links_; }
  // Body of a link name: "L0".."Ln", "base", a URDF link name (also of a lumped side link);
  // InputError naming `what` otherwise.
  int body_index(const std::string& name, const std::string& what) const;

  // The first obstacle containing point p (base frame, m), or -1. Mesh obstacles are surfaces:
  // only points on them count.
  int obstacle_at(const Eigen::Vector3d& p) const;

  // Upper bound on how far any point of body `body` (1..n) moves along the straight joint-space
  // motion by dq (n values, rad): Σ_j |dq_j| · R_j, R_j bounding the distance from joint j's
  // axis to the body over all configurations.
  double motion_bound(int body, const double* dq) const;
  // The same bound for body b as seen from body a < b (a self pair's relative motion): only
  // joints a+1..b move b relative to a, Σ_{a<j≤b} |dq_j| · R_bj — much tighter than the sum of
  // both bodies' bounds when the pair sits far out on the chain (a wrist against a forearm).
  double relative_motion_bound(int a, int b, const double* dq) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  void build_self_pairs(const CollisionSettings& s);
  std::vector<AllowedPair> sample_allowed_pairs(
      const std::vector<std::pair<std::string, std::string>>& open,
      const std::map<std::pair<std::string, std::string>, std::vector<std::pair<int, int>>>& shape_pairs,
      int samples) const;
  static constexpr std::uint64_t kMatrixSeed = 0;  // the sampled matrix's seed (docs/collision.md)

  const Robot& robot_;
  std::vector<Obstacle> obstacles_;
  std::vector<std::pair<int, int>> self_pairs_;
  std::vector<AllowedPair> allowed_;
  std::string matrix_source_;
  double clearance_ = 0;
  bool active_ = false;
  std::vector<std::vector<double>> reach_;  // reach_[body][joint]
  std::vector<std::vector<Shape>> bodies_;
  std::vector<std::vector<std::string>> shape_links_;
  std::vector<std::string> names_;
  std::vector<std::vector<std::string>> aliases_;
  std::unique_ptr<Impl> impl_;
};

class CollisionQuery {
 public:
  explicit CollisionQuery(const CollisionWorld& world);
  ~CollisionQuery();
  CollisionQuery(CollisionQuery&&) noexcept;

  // Does configuration q (n angles, rad, not checked) collide? The first contact found is
  // written to *c (its distance is 0 for overlapping shapes, else the gap below the clearance).
  bool collides(const double* q, Contact* c = nullptr);
  // Smallest distance between checked pairs (0 when some pair overlaps), with that pair.
  double distance(const double* q, Contact* c = nullptr);
  // Per robot body (n + 1 values): distance to the nearest obstacle; per self pair (in
  // world.self_pairs() order): the pair's distance. Infinity where there is nothing.
  // rel_err > 0: each value is a lower bound of the distance within that relative error (faster).
  void clearances(const double* q, double* body_to_obstacles, double* pair_distance, double rel_err = 0);
  // The same, except that where a bounding-sphere lower bound already reaches enough_body[b]
  // (enough_pair[p]) that lower bound is written instead of the distance (no narrowphase): what a
  // certificate needs when it only asks whether each distance exceeds a threshold.
  void clearances_at_least(const double* q, double* body_to_obstacles, double* pair_distance, double rel_err,
                           const double* enough_body, const double* enough_pair);

 private:
  void place(const double* q);
  // After place(): a lower bound of the distance between robot shapes ka and kb, and their
  // distance (pair_distance's rel_err and at_least).
  double lower_bound(int ka, int kb) const;
  double shape_pair_distance(int ka, int kb, double rel_err, double at_least) const;
  friend class CollisionWorld;
  const CollisionWorld* world_;
  struct State;
  std::unique_ptr<State> s_;
};

// Obstacles from the YAML text of an `obstacles:` list (the scenario's format, docs/collision.md);
// mesh files relative to the folder of `source`; errors name `source` and the field.
std::vector<Obstacle> obstacles_from_yaml(const std::string& yaml_text, const std::string& source);

// A joint-space motion: straight segments between the configurations Q[k] at times t[k].
struct MotionCheck {
  bool ok = true;             // no contact along the whole motion
  Contact contact;            // the first contact, when !ok
  double time = NAN;          // s, when it begins: the earliest contact along the motion (to 1e-6 rad)
  Eigen::VectorXd q;          // that configuration
  double min_distance = INFINITY;  // m, smallest distance at the checked configurations
  // The closest approach: where min_distance was met (the first contact, when !ok) and the pair.
  Contact closest;
  double closest_time = NAN;  // s
  std::string pair, closest_pair;  // CollisionWorld::describe of contact and closest
  std::int64_t checked = 0;   // configurations checked (samples and refinements)
  // The deadline came before the check could decide: not certified (ok is false, no contact).
  bool timed_out = false;
  // When the last configuration's check began (recorded when a deadline is given).
  std::chrono::steady_clock::time_point last_evaluation{};
};

// Certified along the segments, not only at the samples: a segment is accepted when every
// body's motion bound is below its distance to what it is checked against (conservative
// advancement), otherwise it is split in two, down to 1e-6 rad. Empty or inactive: ok.
MotionCheck check_motion(const CollisionWorld& world, const std::vector<double>& t,
                         const std::vector<Eigen::VectorXd>& Q);
// certify_only: only ok, contact and time are wanted (a planner's motion validator): distances
// are computed only as far as the certificate needs them (bounding spheres that clear the whole
// motion's bound need no narrowphase), so min_distance and closest are not the closest approach.
// cq: the caller's query of the same world (reused: no allocation per call).
// deadline: no configuration's check begins after it; a check cut short returns timed_out (so a
// call outlives the deadline by at most one configuration's distances).
MotionCheck check_motion(CollisionQuery& cq, const CollisionWorld& world, const std::vector<double>& t,
                         const std::vector<Eigen::VectorXd>& Q, bool certify_only,
                         std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());

}  // namespace freeswing
