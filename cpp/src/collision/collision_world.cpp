// FCL-backed collision checking: the obstacles in a dynamic AABB tree (built once, queried by
// every thread), the robot's body shapes placed per query, self pairs pre-filtered by the
// bodies' bounding boxes.
#include "freeswing/collision/collision_world.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/RSS.h>
#include <fcl/math/bv/utility.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <omp.h>

#include <algorithm>
#include <array>
#include <optional>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "collision/allowed_matrix.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/parallel.hpp"

namespace freeswing {

namespace {

using Geom = std::shared_ptr<fcl::CollisionGeometryd>;

// A link mesh convex to within 1 % of its size (every vertex at most that far in front of any
// face's plane; decimated collision hulls such as example-robot-data's Panda: 0.3-1 mm) is
// checked as the convex hull of its vertices: solid, conservative (it contains the mesh), and
// GJK on it is two orders of magnitude faster than the triangle-mesh distance. The hull's faces
// are not needed: FCL's support function then searches the vertices linearly (exact).
std::shared_ptr<fcl::Convexd> convex_hull_of(const Shape& s) {
  std::vector<Eigen::Vector3d> v = s.vertices;
  std::sort(v.begin(), v.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  v.erase(std::unique(v.begin(), v.end()), v.end());  // STL files repeat every shared vertex
  Eigen::Vector3d lo = v.front(), hi = v.front();
  for (const auto& x : v) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double tol = 0.01 * (hi - lo).norm();
  // Faces wound outwards (every vertex behind every plane) or all inwards (every one in front).
  bool outward = true, inward = true;
  for (const auto& t : s.triangles) {
    const Eigen::Vector3d &a = s.vertices[t[0]], &b = s.vertices[t[1]], &c = s.vertices[t[2]];
    const Eigen::Vector3d nrm = (b - a).cross(c - a);
    if (!(nrm.norm() > 0)) continue;  // a degenerate triangle has no plane
    const Eigen::Vector3d u = nrm.normalized();
    for (const auto& x : v) {
      const double h = u.dot(x - a);
      outward = outward && h <= tol, inward = inward && h >= -tol;
    }
    if (!outward && !inward) return nullptr;
  }
  auto verts = std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(v));
  auto faces = std::make_shared<const std::vector<int>>();
  return std::make_shared<fcl::Convexd>(verts, 0, faces);
}

// The vertices of a mesh that is not convex, as an FCL convex (it marks the shape as such, and
// its rectangle-swept sphere is fitted to them: a lower bound before the triangle-mesh distance).
// GJK on it is not used as a bound: its support step scans every vertex, and its distance is an
// upper estimate until it converges (tests/cpp/collision: ThresholdedSelfDistancesAreLowerBounds).
std::shared_ptr<fcl::Convexd> vertex_hull(const Shape& s) {
  std::vector<Eigen::Vector3d> v = s.vertices;
  std::sort(v.begin(), v.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  v.erase(std::unique(v.begin(), v.end()), v.end());
  auto c = std::make_shared<fcl::Convexd>(std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(v)), 0,
                                          std::make_shared<const std::vector<int>>());
  c->computeLocalAABB();
  return c;
}

Geom make_geometry(const Shape& s, const std::string& what, bool convex_if_near = false) {
  auto positive = [&](double x, const char* f) {
    require(std::isfinite(x) && x > 0, what + ": " + s.kind_name() + " " + f + " must be > 0 (m)");
  };
  switch (s.kind) {
    case Shape::Kind::Box:
      for (int a = 0; a < 3; ++a) positive(s.size(a), "size");
      return std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z());
    case Shape::Kind::Sphere:
      positive(s.radius, "radius");
      return std::make_shared<fcl::Sphered>(s.radius);
    case Shape::Kind::Cylinder:
      positive(s.radius, "radius"), positive(s.length, "length");
      return std::make_shared<fcl::Cylinderd>(s.radius, s.length);
    case Shape::Kind::Capsule:
      positive(s.radius, "radius"), positive(s.length, "length");
      return std::make_shared<fcl::Capsuled>(s.radius, s.length);
    default: {
      require(!s.triangles.empty(), what + ": mesh has no triangles");
      if (convex_if_near)
        if (auto c = convex_hull_of(s)) {
          c->computeLocalAABB();
          return c;
        }
      auto m = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> tri;
      tri.reserve(s.triangles.size());
      const int nv = static_cast<int>(s.vertices.size());
      for (const auto& t : s.triangles) {
        require(t[0] >= 0 && t[1] >= 0 && t[2] >= 0 && t[0] < nv && t[1] < nv && t[2] < nv,
                what + ": mesh triangle refers to a missing vertex");
        tri.emplace_back(t[0], t[1], t[2]);
      }
      m->beginModel();
      m->addSubModel(s.vertices, tri);
      m->endModel();
      m->computeLocalAABB();
      return m;
    }
  }
}

// A rectangle-swept sphere that contains a primitive, in the shape's frame (FCL's RSS: axis
// columns along the rectangle's long side, its short side and its normal; To its corner): a
// sphere is a point swept, a capsule a segment, a cylinder lies inside the capsule of its axis,
// a box inside its mid-plane rectangle (the two longest sides) swept by half its shortest side.
fcl::RSSd primitive_rss(const Shape& s) {
  fcl::RSSd r;
  r.axis.setIdentity();
  r.To.setZero();
  r.l[0] = r.l[1] = 0;
  r.r = s.radius;
  if (s.kind == Shape::Kind::Capsule || s.kind == Shape::Kind::Cylinder) {
    r.axis.col(0) = Eigen::Vector3d::UnitZ(), r.axis.col(1) = Eigen::Vector3d::UnitX(),
    r.axis.col(2) = Eigen::Vector3d::UnitY();
    r.To = Eigen::Vector3d(0, 0, -0.5 * s.length);
    r.l[0] = s.length;
  } else if (s.kind == Shape::Kind::Box) {
    std::array<int, 3> ax{0, 1, 2};
    std::sort(ax.begin(), ax.end(), [&](int a, int b) { return s.size(a) > s.size(b); });
    const Eigen::Vector3d e0 = Eigen::Vector3d::Unit(ax[0]), e1 = Eigen::Vector3d::Unit(ax[1]);
    r.axis.col(0) = e0, r.axis.col(1) = e1, r.axis.col(2) = e0.cross(e1);
    r.To = -0.5 * s.size(ax[0]) * e0 - 0.5 * s.size(ax[1]) * e1;
    r.l[0] = s.size(ax[0]), r.l[1] = s.size(ax[1]);
    r.r = 0.5 * s.size(ax[2]);
  }
  return r;
}

// A collision object whose bounding box is padded by the clearance, so that the broadphase
// reports every pair closer than it.
class PaddedObject : public fcl::CollisionObjectd {
 public:
  PaddedObject(const Geom& g, const Eigen::Isometry3d& T, double pad) : fcl::CollisionObjectd(g, T) {
    computeAABB();
    aabb.min_ -= Eigen::Vector3d::Constant(pad);
    aabb.max_ += Eigen::Vector3d::Constant(pad);
  }
};

bool spheres_apart(const Eigen::Vector3d& a, double ra, const Eigen::Vector3d& b, double rb) {
  return (a - b).squaredNorm() > (ra + rb) * (ra + rb);
}

bool aabb_near(const fcl::AABBd& a, const fcl::AABBd& b, double pad) {
  return (a.min_.array() <= b.max_.array() + pad).all() && (b.min_.array() <= a.max_.array() + pad).all();
}

// Narrowphase: the pair's distance, 0 when the shapes overlap. rel_err > 0: a lower bound within
// that relative error (FCL prunes the bounding-volume pairs that cannot bring the distance below
// (1 + rel_err)⁻¹ of the best found, so the best found divided by 1 + rel_err bounds it from below).
// at_least: only whether the distance reaches it is wanted; for a mesh (against a mesh or any
// shape) FCL's traversal then starts from that bound as the best found, so it prunes every
// bounding-volume pair that cannot come closer (most of them), and a result at the bound means
// "at least at_least".
double pair_distance(const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b, double rel_err = 0,
                     double at_least = INFINITY) {
  // Two convex shapes or two meshes: the distance first, and the collision test only when it
  // is small. GJK's distance is not trusted at an overlap (it reported up to 0.23 mm for hulls
  // that FCL's collision test and an independent linear program find intersecting, 3 of 150
  // contact boundaries of the Panda), so below kOverlapGuard the collision test decides, as it
  // does for every pair of other kinds (before the distance, where their boxes meet). Far
  // pairs, most of them, skip the collision test.
  constexpr double kOverlapGuard = 0.01;  // m
  const bool convex = a->getNodeType() == fcl::GEOM_CONVEX && b->getNodeType() == fcl::GEOM_CONVEX;
  const bool meshes = a->getObjectType() == fcl::OT_BVH && b->getObjectType() == fcl::OT_BVH;
  // A mesh against anything: FCL's traversal prunes from the result's starting distance.
  const bool traversal = a->getObjectType() == fcl::OT_BVH || b->getObjectType() == fcl::OT_BVH;
  auto overlap = [&] {
    if (!aabb_near(a->getAABB(), b->getAABB(), 0)) return false;  // disjoint boxes cannot overlap
    fcl::CollisionRequestd creq;
    creq.gjk_solver_type = fcl::GST_INDEP;
    fcl::CollisionResultd cres;
    return fcl::collide(a, b, creq, cres) > 0;
  };
  if (!convex && !meshes && overlap()) return 0.0;
  fcl::DistanceRequestd dreq;
  dreq.gjk_solver_type = fcl::GST_INDEP;
  dreq.distance_tolerance = 1e-9;  // GJK stops within this of the true distance
  dreq.rel_err = rel_err;
  fcl::DistanceResultd dres;
  const double cap = at_least * (1 + rel_err);
  if (traversal && std::isfinite(at_least)) dres.min_distance = cap;
  const double raw = fcl::distance(a, b, dreq, dres);
  if (traversal && raw >= cap) return at_least;  // nothing closer than the cap: at least at_least
  const double d = std::max(0.0, raw) / (1 + rel_err);
  if ((convex || meshes) && d < kOverlapGuard && overlap()) return 0.0;
  return d;
}

bool pair_hits(const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b, double clearance, double& dist) {
  if (clearance <= 0) {
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    dist = 0;
    return fcl::collide(a, b, req, res) > 0;
  }
  dist = pair_distance(a, b);
  return dist < clearance;
}

}  // namespace

struct CollisionWorld::Impl {
  struct BodyShape {
    int body;
    Geom geom;
    Eigen::Isometry3d pose;  // in the body's frame
    // A convex shape's rectangle-swept sphere (FCL's fit, in the shape's frame): it contains the
    // shape, so the distance between two of them bounds the shapes' distance from below.
    bool has_rss = false;
    fcl::RSSd rss;
    // A mesh that is not convex: its convex hull (its vertices; the RSS below is fitted to them).
    std::shared_ptr<fcl::Convexd> hull;
    // A mesh checked as its hull (convex within 1 %): its triangles too, for the distance to a
    // mesh that is not convex. FCL's mesh-to-convex distance runs GJK against every triangle the
    // traversal reaches, each support step a scan of the hull's vertices (TIAGo Pro: seconds a
    // configuration); mesh-to-mesh prunes by bounding volumes instead.
    Geom mesh_bvh;
    std::string link;  // the URDF link it belongs to (the body's name for DH robots)
  };
  std::vector<BodyShape> shapes;             // robot shapes, by body
  std::vector<std::vector<int>> by_body;     // shape indices per body
  std::vector<std::vector<std::pair<int, int>>> pair_shapes;  // per self pair: its shape pairs checked
  std::vector<std::unique_ptr<PaddedObject>> obstacle_objects;
  // Bounding spheres of the obstacles (base frame, radius padded by the clearance): a pair whose
  // spheres are apart needs no narrowphase. It rejects about half the pairs the boxes pass
  // (long booms and turned boxes have loose axis-aligned boxes), and FCL's narrowphase is
  // most of the cost (bench/bench_collision_broadphase.cpp).
  std::vector<Eigen::Vector3d> obstacle_centre;
  std::vector<double> obstacle_radius;
  fcl::DynamicAABBTreeCollisionManagerd manager;
};

namespace {
// Up to this many obstacles, collides() scans them linearly (bounding sphere, box, narrowphase):
// for the 20 primitives of the benchmark the scan is faster than the tree's traversal. Beyond
// it, the dynamic AABB tree (with the same sphere test before the narrowphase).
constexpr size_t kLinearScanMax = 64;
}  // namespace

struct CollisionQuery::State {
  struct Candidate {
    double lb;  // a lower bound of the shape pair's distance
    int p, ka, kb;
  };
  std::vector<Candidate> candidates;                            // distance()'s shape pairs
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;  // per robot shape
  // Per hull shape that keeps its mesh's triangles (BodyShape::mesh_bvh): that mesh, placed as
  // the hull when measured against a mesh that is not convex. Built once (FCL's object
  // constructor recomputes the geometry's bounds, a pass over every vertex).
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> mesh_objects;
  std::vector<Eigen::Vector3d> centre;                          // its bounding sphere's centre
  std::vector<fcl::AABBd> body_box;
  std::vector<Frame> frames;
};

namespace {

// Why a URDF mesh file is missing, and how to go on.
std::string missing_mesh_message(const std::string& what, const std::string& uri, const std::string& resolved,
                                 const std::string& robot_file) {
  namespace fs = std::filesystem;
  const std::string dir = fs::path(robot_file).parent_path().string();
  std::string m = what + ": mesh '" + uri + "' not found";
  if (uri.rfind("package://", 0) == 0)
    m += " (a package:// path is looked up as <folder>/<path> and <folder>/<package>/<path> in the URDF's folder '" +
         dir + "' and every folder above it: copy the package's mesh folder there, keeping its layout)";
  else if (uri.rfind("file://", 0) == 0 || fs::path(uri).is_absolute())
    m += " (an absolute path: the file is not at '" + resolved + "'; fix the path in the URDF or restore the file)";
  else
    m += " (a relative path, relative to the URDF's folder: looked for '" + resolved +
         "'; copy the meshes next to the URDF keeping their relative layout)";
  return m + "; or check no collisions, which reads no mesh: collision: {self: false} and no obstacles";
}

}  // namespace

CollisionWorld::CollisionWorld(const Robot& robot, std::vector<Obstacle> obstacles, const CollisionSettings& s)
    : robot_(robot), obstacles_(std::move(obstacles)), clearance_(s.clearance), impl_(std::make_unique<Impl>()) {
  require(std::isfinite(s.clearance) && s.clearance >= 0, "collision.clearance: must be a finite length >= 0 (m)");
  require(s.matrix_samples >= 0 && s.matrix_samples <= 10000000, "collision.matrix_samples: must be in 0..10000000");
  // The robot's shapes, moved from body frame i to the frame after Rz(q_i). Read only when a
  // check needs them (self-collision or obstacles): a URDF copied without its meshes works with
  // collision: {self: false} and no obstacles.
  const int B = robot.n() + 1;
  const bool load = s.self || !obstacles_.empty() || s.load_shapes;
  bodies_.resize(B);
  aliases_.resize(B);
  std::vector<std::vector<std::string>>& shape_links = shape_links_;
  shape_links.assign(B, {});
  for (int b = 0; b < B; ++b)
    names_.push_back(b < static_cast<int>(robot.link_labels().size()) ? robot.link_labels()[b] : "L" + std::to_string(b));
  for (int b = 0; b < B && b < static_cast<int>(robot.collision().size()); ++b) {
    const Eigen::Isometry3d F = b == 0 ? Eigen::Isometry3d::Identity() : robot.body(b - 1);
    for (const CollisionShape& c : robot.collision()[b]) {
      if (!c.link.empty() && c.link != names_[b] &&
          std::find(aliases_[b].begin(), aliases_[b].end(), c.link) == aliases_[b].end())
        aliases_[b].push_back(c.link);
      if (!load) continue;
      const Eigen::Isometry3d T = F * c.pose;
      const std::string what = robot.source() + ": link '" + (c.link.empty() ? names_[b] : c.link) + "': collision";
      switch (c.type) {
        case CollisionShape::Type::Box: bodies_[b].push_back(Shape::box(c.size, T)); break;
        case CollisionShape::Type::Sphere: bodies_[b].push_back(Shape::sphere(c.size(0), Eigen::Vector3d::Zero())), bodies_[b].back().pose = T; break;
        case CollisionShape::Type::Cylinder: bodies_[b].push_back(Shape::cylinder(c.size(0), c.size(1), T)); break;
        case CollisionShape::Type::Capsule:
          if (c.size(1) > 0) {
            Shape sh = Shape::cylinder(c.size(0), c.size(1), T);
            sh.kind = Shape::Kind::Capsule;
            bodies_[b].push_back(sh);
          } else {
            bodies_[b].push_back(Shape::sphere(c.size(0), Eigen::Vector3d::Zero())), bodies_[b].back().pose = T;
          }
          break;
        case CollisionShape::Type::Mesh: {
          const std::string file = resolve_mesh_path(c.mesh, robot.source());
          std::error_code ec;
          // Not there at all: say how to go on. A path that is there but is no regular file (a
          // FIFO, a directory, procfs) is refused, naming what it is, by the input-file reader.
          if (!std::filesystem::exists(file, ec))
            throw InputError(missing_mesh_message(what, c.mesh, file, robot.source()));
          bodies_[b].push_back(Shape::mesh(file, c.size, T, what));
          break;
        }
      }
      shape_links[b].push_back(c.link.empty() ? names_[b] : c.link);
    }
  }
  impl_->by_body.resize(B);
  for (int b = 0; b < B; ++b)
    for (size_t i = 0; i < bodies_[b].size(); ++i) {
      Shape& sh = bodies_[b][i];
      impl_->by_body[b].push_back(static_cast<int>(impl_->shapes.size()));
      impl_->shapes.push_back({b, make_geometry(sh, "robot '" + robot.name() + "', link " + names_[b], true), sh.pose});
      Impl::BodyShape& added = impl_->shapes.back();
      added.link = shape_links[b][i];
      sh.convex = added.geom->getNodeType() == fcl::GEOM_CONVEX;
      if (sh.convex) {
        const auto& v = static_cast<const fcl::Convexd&>(*added.geom).getVertices();
        fcl::fit(v.data(), static_cast<int>(v.size()), added.rss);
        added.has_rss = true;
        if (sh.kind == Shape::Kind::Mesh) added.mesh_bvh = make_geometry(sh, "robot '" + robot.name() + "', link " + names_[b]);
      } else if (added.geom->getObjectType() == fcl::OT_BVH) {
        added.hull = vertex_hull(sh);
        const auto& v = added.hull->getVertices();  // the rss contains the hull, so the mesh
        fcl::fit(v.data(), static_cast<int>(v.size()), added.rss);
        added.has_rss = true;
      } else {
        added.rss = primitive_rss(sh);
        added.has_rss = true;
      }
    }
  std::set<std::string> names;
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    const Obstacle& o = obstacles_[k];
    const std::string what = "obstacles[" + std::to_string(k) + "] ('" + o.name + "')";
    require(!o.name.empty(), "obstacles[" + std::to_string(k) + "]: needs a name");
    require(names.insert(o.name).second, what + ": the name is used twice");
    require(o.shape.pose.matrix().allFinite(), what + ": pose is not finite");
    auto obj = std::make_unique<PaddedObject>(make_geometry(o.shape, what), o.shape.pose, clearance_);
    obj->setUserData(reinterpret_cast<void*>(k + 1));  // 0 (null) marks robot objects
    const fcl::CollisionGeometryd& g = *obj->collisionGeometry();
    impl_->obstacle_centre.push_back(o.shape.pose * g.aabb_center);
    impl_->obstacle_radius.push_back(g.aabb_radius + clearance_);
    impl_->obstacle_objects.push_back(std::move(obj));
  }
  for (auto& o : impl_->obstacle_objects) impl_->manager.registerObject(o.get());
  impl_->manager.setup();

  // Motion bounds: distance from joint j's origin to any point of body i is at most the chain
  // length between their frames plus the body's reach about its own frame.
  const int n = robot.n();
  reach_.assign(B, std::vector<double>(n, 0.0));
  for (int i = 1; i < B; ++i) {
    double body_reach = 0;
    for (const Shape& sh : bodies_[i]) body_reach = std::max(body_reach, sh.reach());
    double chain = 0;
    for (int j = i - 1; j >= 0; --j) {
      reach_[i][j] = chain + body_reach;
      if (j > 0) chain += robot.after(j - 1).translation().norm();
    }
  }

  if (s.self) build_self_pairs(s);
  active_ = !impl_->shapes.empty() && (!obstacles_.empty() || !self_pairs_.empty());
}

// Self pairs, as MoveIt does it: every two shapes on different bodies, except link pairs that
// are allowed (docs/collision.md): adjacent links, the SRDF's <disable_collisions> or the sampled
// matrix, and the user's allowed_pairs (whole bodies). A body pair with no shape pair left is
// not checked.
void CollisionWorld::build_self_pairs(const CollisionSettings& s) {
  const int B = robot_.n() + 1;
  auto& I = *impl_;
  auto key = [](std::string a, std::string b) { return a < b ? std::make_pair(a, b) : std::make_pair(b, a); };
  std::set<std::pair<int, int>> user;
  for (const auto& [a, b] : s.allowed_pairs) {
    int i = body_index(a, "collision.allowed_pairs"), j = body_index(b, "collision.allowed_pairs");
    user.insert({std::min(i, j), std::max(i, j)});
  }
  const bool urdf_tree = !robot_.link_tree().empty();
  std::map<std::pair<std::string, std::string>, std::string> why;  // allowed link pairs
  // Adjacency. URDF: links joined in the tree, or through links that carry no geometry (MoveIt's
  // rule). DH YAML: consecutive bodies, or joined only through shapeless zero-length bodies.
  std::set<std::pair<std::string, std::string>> adjacent;
  if (urdf_tree) {
    std::set<std::string> has_geometry;
    for (const auto& sh : I.shapes) has_geometry.insert(sh.link);
    std::map<std::string, std::set<std::string>> nb;
    for (const auto& [child, parent] : robot_.link_tree())
      if (!parent.empty()) nb[child].insert(parent), nb[parent].insert(child);
    // Merge each geometry-less link into its neighbours: they become adjacent to one another.
    for (const auto& [child, parent] : robot_.link_tree()) {
      (void)parent;
      if (has_geometry.count(child)) continue;
      const std::set<std::string> around = nb[child];
      for (const auto& u : around)
        for (const auto& v : around)
          if (u != v) nb[u].insert(v);
    }
    for (const auto& [u, vs] : nb)
      for (const auto& v : vs) adjacent.insert(key(u, v));
  }
  auto body_adjacent = [&](int a, int b) {
    bool adj = true;
    for (int m = a + 1; m < b; ++m)
      adj = adj && I.by_body[m].empty() && robot_.after(m - 1).translation().norm() < 1e-9;
    return adj;
  };
  // Candidate link pairs (between bodies) and their shape pairs.
  std::map<std::pair<std::string, std::string>, std::vector<std::pair<int, int>>> candidates;
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> bodies_of;
  for (int a = 0; a < B; ++a)
    for (int b = a + 1; b < B; ++b) {
      if (I.by_body[a].empty() || I.by_body[b].empty()) continue;
      if (!urdf_tree && body_adjacent(a, b)) continue;
      for (int ka : I.by_body[a])
        for (int kb : I.by_body[b]) {
          const auto k = key(I.shapes[ka].link, I.shapes[kb].link);
          if (k.first == k.second) continue;
          candidates[k].push_back({ka, kb});
          bodies_of[k] = {a, b};
        }
    }
  for (const auto& [k, sp] : candidates) {
    (void)sp;
    if (adjacent.count(k)) why[k] = "adjacent";
    else if (user.count(bodies_of[k])) why[k] = "user";
  }
  // The SRDF, or the sampled matrix.
  if (!s.srdf.empty()) {
    for (const AllowedPair& p : detail::read_srdf_disabled(s.srdf)) {
      const auto k = key(p.link1, p.link2);
      if (candidates.count(k) && !why.count(k)) why[k] = p.reason;
    }
    matrix_source_ = "srdf";
  } else if (urdf_tree && s.matrix_samples > 0) {
    std::vector<std::pair<std::string, std::string>> open;
    for (const auto& [k, sp] : candidates)
      if (!why.count(k)) open.push_back(k);
    // Cache key: the URDF's bytes, the posed shapes (chain, off-chain joints), the open pairs,
    // the samples and the seed.
    // v2: Collada meshes read as authored (v1 turned Z_UP ones to assimp's Y_UP, which the
    // bounds' radius below did not see).
    std::uint64_t h = detail::fnv1a("freeswing-acm-v2");
    {
      std::ifstream f(robot_.source(), std::ios::binary);
      std::ostringstream ss;
      ss << f.rdbuf();
      h = detail::fnv1a(ss.str(), h);
      std::ostringstream o;
      o.precision(17);
      for (const auto& sh : I.shapes) o << sh.body << ' ' << sh.link << ' ' << sh.pose.matrix() << ' ' << sh.geom->aabb_radius << ' '
                                     << sh.geom->aabb_center.transpose() << '\n';
      for (const auto& k : open) o << k.first << ' ' << k.second << '\n';
      for (const Joint& j : robot_.joints()) o << j.lower << ' ' << j.upper << '\n';
      o << s.matrix_samples << ' ' << kMatrixSeed;
      h = detail::fnv1a(o.str(), h);
    }
    const std::string cache = detail::matrix_cache_path(h);
    std::vector<AllowedPair> found;
    if (detail::read_cached_matrix(cache, h, found)) {
      matrix_source_ = "cache";
    } else {
      found = sample_allowed_pairs(open, candidates, s.matrix_samples);
      detail::write_cached_matrix(cache, h, found);
      matrix_source_ = "sampled";
    }
    for (const AllowedPair& p : found) {
      const auto k = key(p.link1, p.link2);
      if (candidates.count(k) && !why.count(k)) why[k] = p.reason;
    }
  }
  for (const auto& [k, r] : why) allowed_.push_back({k.first, k.second, r});
  // What is left, per body pair.
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> left;
  for (const auto& [k, sp] : candidates)
    if (!why.count(k)) {
      auto& v = left[bodies_of[k]];
      v.insert(v.end(), sp.begin(), sp.end());
    }
  for (auto& [ab, sp] : left) {
    std::sort(sp.begin(), sp.end());
    self_pairs_.push_back(ab);
    I.pair_shapes.push_back(std::move(sp));
  }
}

// MoveIt's setup assistant's rules over the open link pairs: "default" in collision at the zero
// configuration (clamped into the limits); then over `samples` configurations, uniform within the
// joint limits (continuous joints over one turn) from seed kMatrixSeed: "always" in collision in
// at least 95 % of them, "never" in none. A pair is sampled until it is known to be neither
// (seen in collision, and free in more than 5 % of the samples), so the answer does not depend
// on the order (blocks of samples are checked in parallel, the tallies merged in order).
std::vector<AllowedPair> CollisionWorld::sample_allowed_pairs(
    const std::vector<std::pair<std::string, std::string>>& open,
    const std::map<std::pair<std::string, std::string>, std::vector<std::pair<int, int>>>& shape_pairs,
    int samples) const {
  const auto& I = *impl_;
  const int n = robot_.n(), P = static_cast<int>(open.size());
  std::vector<AllowedPair> out;
  if (P == 0) return out;
  std::vector<const std::vector<std::pair<int, int>>*> sp(P);
  for (int p = 0; p < P; ++p) sp[p] = &shape_pairs.at(open[p]);
  auto pair_collides = [&](CollisionQuery& cq, int p) {
    for (const auto& [ka, kb] : *sp[p]) {
      const auto& oa = *cq.s_->objects[ka];
      const auto& ob = *cq.s_->objects[kb];
      if (spheres_apart(cq.s_->centre[ka], I.shapes[ka].geom->aabb_radius, cq.s_->centre[kb],
                        I.shapes[kb].geom->aabb_radius) ||
          !oa.getAABB().overlap(ob.getAABB()))
        continue;
      fcl::CollisionRequestd req;
      fcl::CollisionResultd res;
      if (fcl::collide(&oa, &ob, req, res) > 0) return true;
    }
    return false;
  };
  std::vector<char> decided(P, 0);
  {
    CollisionQuery cq(*this);
    std::vector<double> q(n);
    for (int i = 0; i < n; ++i) q[i] = clamp_to_limits(robot_.joints()[i], 0.0);
    cq.place(q.data());
    for (int p = 0; p < P; ++p)
      if (pair_collides(cq, p)) out.push_back({open[p].first, open[p].second, "default"}), decided[p] = 1;
  }
  std::vector<long> hit(P, 0), free_(P, 0);
  const long free_enough = static_cast<long>(0.05 * samples);  // more free samples: never "always"
  constexpr int kBlock = 256;
  const int T = std::max(1, num_threads());
  std::vector<CollisionQuery> queries;
  for (int t = 0; t < T; ++t) queries.emplace_back(*this);
  std::vector<int> live;
  for (int start = 0; start < samples; start += kBlock) {
    live.clear();
    for (int p = 0; p < P; ++p)
      if (!decided[p]) live.push_back(p);
    if (live.empty()) break;
    const int m = std::min(kBlock, samples - start);
    std::vector<char> hits(static_cast<size_t>(m) * live.size(), 0);
#pragma omp parallel for num_threads(T) schedule(dynamic, 8)
    for (int i = 0; i < m; ++i) {
      CollisionQuery& cq = queries[omp_get_thread_num()];
      SampleRng rng(kMatrixSeed, static_cast<std::uint64_t>(start + i));
      std::vector<double> q(n);
      for (int j = 0; j < n; ++j) {
        const Joint& J = robot_.joints()[j];
        const double lo = J.continuous ? -M_PI : J.lower, hi = J.continuous ? M_PI : J.upper;
        q[j] = lo + (hi - lo) * rng.uniform();
      }
      cq.place(q.data());
      for (size_t l = 0; l < live.size(); ++l) hits[i * live.size() + l] = pair_collides(cq, live[l]);
    }
    for (size_t l = 0; l < live.size(); ++l) {
      const int p = live[l];
      for (int i = 0; i < m; ++i) (hits[i * live.size() + l] ? hit[p] : free_[p])++;
      if (hit[p] > 0 && free_[p] > free_enough) decided[p] = 1;
    }
  }
  for (int p = 0; p < P; ++p) {
    if (decided[p]) continue;
    if (hit[p] == 0) out.push_back({open[p].first, open[p].second, "never"});
    else if (free_[p] <= free_enough) out.push_back({open[p].first, open[p].second, "always"});
  }
  return out;
}

double CollisionWorld::penetration_depth(const double* q, const Contact& c) const {
  if (!c.valid() || c.obstacle < 0 && c.other < 0) return 0;
  CollisionQuery cq(*this);
  cq.place(q);
  const auto& I = *impl_;
  double depth = 0;
  auto deepest = [&](const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b) {
    fcl::CollisionRequestd req(1, true);
    fcl::CollisionResultd res;
    if (fcl::collide(a, b, req, res) > 0)
      for (size_t i = 0; i < res.numContacts(); ++i) depth = std::max(depth, res.getContact(i).penetration_depth);
  };
  for (int ka : I.by_body[c.body]) {
    if (c.obstacle >= 0) deepest(cq.s_->objects[ka].get(), I.obstacle_objects[c.obstacle].get());
    else
      for (int kb : I.by_body[c.other]) deepest(cq.s_->objects[ka].get(), cq.s_->objects[kb].get());
  }
  return depth;
}

CollisionWorld::~CollisionWorld() = default;

double CollisionWorld::motion_bound(int body, const double* dq) const {
  double b = 0;
  for (int j = 0; j < body && j < robot_.n(); ++j) b += std::abs(dq[j]) * reach_[body][j];
  return b;
}

double CollisionWorld::relative_motion_bound(int a, int b, const double* dq) const {
  if (a > b) std::swap(a, b);
  double s = 0;
  for (int j = std::max(a, 0); j < b && j < robot_.n(); ++j) s += std::abs(dq[j]) * reach_[b][j];
  return s;
}

int CollisionWorld::obstacle_at(const Eigen::Vector3d& p) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = p;
  fcl::CollisionObjectd point(std::make_shared<fcl::Sphered>(1e-9), T);
  point.setUserData(nullptr);
  for (size_t k = 0; k < impl_->obstacle_objects.size(); ++k) {
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    if (fcl::collide(&point, impl_->obstacle_objects[k].get(), req, res) > 0) return static_cast<int>(k);
  }
  return -1;
}

const std::string& CollisionWorld::body_name(int body) const { return names_.at(body); }

int CollisionWorld::body_index(const std::string& name, const std::string& what) const {
  const int n = static_cast<int>(names_.size());
  for (int i = 0; i < n; ++i) {
    if (name == names_[i]) return i;
    for (const auto& a : aliases_[i])
      if (name == a) return i;
  }
  if (name == "base") return 0;
  if (name.size() >= 2 && (name[0] == 'L' || name[0] == 'l') && name.size() < 5 &&
      name.find_first_not_of("0123456789", 1) == std::string::npos) {
    const int i = std::stoi(name.substr(1));
    if (i >= 0 && i < n) return i;
  }
  std::string known;
  for (int i = 0; i < n; ++i) known += (known.empty() ? "" : ", ") + names_[i];
  throw InputError(what + ": unknown link '" + name + "' (links: " + known + "; or L0..L" +
                   std::to_string(n - 1) + ")");
}

std::string CollisionWorld::describe(const Contact& c) const {
  if (!c.valid()) return "nothing";
  if (c.obstacle >= 0) return "link " + body_name(c.body) + " and obstacle '" + obstacles_[c.obstacle].name + "'";
  return "links " + body_name(c.body) + " and " + body_name(c.other);
}

CollisionQuery::CollisionQuery(const CollisionWorld& w) : world_(&w), s_(std::make_unique<State>()) {
  const auto& I = w.impl();
  for (const auto& sh : I.shapes) {
    s_->objects.push_back(std::make_unique<fcl::CollisionObjectd>(sh.geom));
    s_->objects.back()->setUserData(nullptr);  // FCL leaves it uninitialized; null = robot object
    s_->mesh_objects.push_back(sh.mesh_bvh ? std::make_unique<fcl::CollisionObjectd>(sh.mesh_bvh) : nullptr);
    if (sh.mesh_bvh) s_->mesh_objects.back()->setUserData(nullptr);
  }
  s_->centre.resize(I.shapes.size());
  s_->body_box.resize(I.by_body.size());
  s_->frames.resize(w.robot().n() + 1);
  // The base does not move.
  for (int k : I.by_body[0]) {
    s_->objects[k]->setTransform(I.shapes[k].pose);
    s_->objects[k]->computeAABB();
    s_->centre[k] = I.shapes[k].pose * I.shapes[k].geom->aabb_center;
  }
  if (!I.by_body[0].empty()) {
    fcl::AABBd box = s_->objects[I.by_body[0][0]]->getAABB();
    for (int k : I.by_body[0]) box += s_->objects[k]->getAABB();
    s_->body_box[0] = box;
  }
}

CollisionQuery::~CollisionQuery() = default;
CollisionQuery::CollisionQuery(CollisionQuery&&) noexcept = default;

void CollisionQuery::place(const double* q) {
  const auto& I = world_->impl();
  const Robot& r = world_->robot();
  joint_frames(r, q, s_->frames.data());
  for (int b = 1; b <= r.n(); ++b) {
    if (I.by_body[b].empty()) continue;
    // The body's frame: joint frame b-1 turned by q_b about its z.
    Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
    M.linear() = s_->frames[b - 1].R * Eigen::AngleAxisd(q[b - 1], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    M.translation() = s_->frames[b - 1].p;
    bool first = true;
    for (int k : I.by_body[b]) {
      fcl::CollisionObjectd& o = *s_->objects[k];
      const Eigen::Isometry3d T = M * I.shapes[k].pose;
      o.setTransform(T);
      o.computeAABB();
      s_->centre[k] = T * I.shapes[k].geom->aabb_center;
      if (first) s_->body_box[b] = o.getAABB(), first = false;
      else s_->body_box[b] += o.getAABB();
    }
  }
}

namespace {

struct HitData {
  double clearance;
  Eigen::Vector3d centre;  // the robot shape's bounding sphere
  double radius;
  const std::vector<Eigen::Vector3d>* obstacle_centre;
  const std::vector<double>* obstacle_radius;
  double dist = INFINITY;
  int obstacle = -1;
};

bool hit_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* h = static_cast<HitData*>(data);
  // o2 (or o1) is the obstacle, the one with user data from the manager.
  fcl::CollisionObjectd* obst = o2->getUserData() ? o2 : o1;
  fcl::CollisionObjectd* link = obst == o2 ? o1 : o2;
  const int j = static_cast<int>(reinterpret_cast<std::intptr_t>(obst->getUserData())) - 1;
  if (spheres_apart(h->centre, h->radius, (*h->obstacle_centre)[j], (*h->obstacle_radius)[j])) return false;
  double d;
  if (pair_hits(link, obst, h->clearance, d)) {
    h->dist = d;
    h->obstacle = j;
    return true;  // stop
  }
  return false;
}

struct DistData {
  double best = INFINITY;
  int obstacle = -1;
  double rel_err = 0;
};

bool dist_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data, double& dist) {
  auto* h = static_cast<DistData*>(data);
  fcl::CollisionObjectd* obst = o2->getUserData() ? o2 : o1;
  fcl::CollisionObjectd* link = obst == o2 ? o1 : o2;
  const double d = pair_distance(link, obst, h->rel_err);
  if (d < h->best) {
    h->best = d;
    h->obstacle = static_cast<int>(reinterpret_cast<std::intptr_t>(obst->getUserData())) - 1;
  }
  dist = h->best;
  return h->best <= 0;  // stop at an overlap
}

}  // namespace

bool CollisionQuery::collides(const double* q, Contact* c) {
  const CollisionWorld& w = *world_;
  if (!w.active()) return false;
  place(q);
  const auto& I = w.impl();
  const double cl = w.clearance();
  // The obstacles' boxes and spheres carry the padding.
  const size_t m = I.obstacle_objects.size();
  if (m > 0 && m <= kLinearScanMax) {
    for (size_t k = 0; k < I.shapes.size(); ++k) {
      const fcl::CollisionObjectd* link = s_->objects[k].get();
      const double r = I.shapes[k].geom->aabb_radius;
      for (size_t j = 0; j < m; ++j) {
        const PaddedObject* o = I.obstacle_objects[j].get();
        if (spheres_apart(s_->centre[k], r, I.obstacle_centre[j], I.obstacle_radius[j]) ||
            !link->getAABB().overlap(o->getAABB()))
          continue;
        double d;
        if (pair_hits(link, o, cl, d)) {
          if (c) *c = Contact{I.shapes[k].body, static_cast<int>(j), -1, d};
          return true;
        }
      }
    }
  } else if (m > 0) {
    for (size_t k = 0; k < I.shapes.size(); ++k) {
      HitData h{cl, s_->centre[k], I.shapes[k].geom->aabb_radius, &I.obstacle_centre, &I.obstacle_radius};
      I.manager.collide(s_->objects[k].get(), &h, hit_callback);
      if (h.obstacle >= 0) {
        if (c) *c = Contact{I.shapes[k].body, h.obstacle, -1, h.dist};
        return true;
      }
    }
  }
  for (size_t p = 0; p < w.self_pairs().size(); ++p) {
    const auto [a, b] = w.self_pairs()[p];
    if (!aabb_near(s_->body_box[a], s_->body_box[b], cl)) continue;
    for (const auto& [ka, kb] : I.pair_shapes[p]) {
        if (spheres_apart(s_->centre[ka], I.shapes[ka].geom->aabb_radius + cl, s_->centre[kb],
                          I.shapes[kb].geom->aabb_radius) ||
            !aabb_near(s_->objects[ka]->getAABB(), s_->objects[kb]->getAABB(), cl))
          continue;
        double d;
        if (pair_hits(s_->objects[ka].get(), s_->objects[kb].get(), cl, d)) {
          if (c) *c = Contact{a, -1, b, d};
          return true;
        }
      }
  }
  return false;
}

double CollisionQuery::lower_bound(int ka, int kb) const {
  const auto& I = world_->impl();
  // Bounding spheres and world-aligned boxes (cheap), then the swept rectangles (far tighter
  // around long links and large meshes, and a fraction of GJK's cost).
  const fcl::AABBd &A = s_->objects[ka]->getAABB(), &Bx = s_->objects[kb]->getAABB();
  const double box_gap = (A.min_ - Bx.max_).cwiseMax(Bx.min_ - A.max_).cwiseMax(0.0).norm();
  const double sphere_gap =
      (s_->centre[ka] - s_->centre[kb]).norm() - I.shapes[ka].geom->aabb_radius - I.shapes[kb].geom->aabb_radius;
  const double lb = std::max(box_gap, sphere_gap);
  if (!I.shapes[ka].has_rss || !I.shapes[kb].has_rss) return lb;
  const Eigen::Isometry3d rel =
      s_->objects[ka]->getTransform().inverse(Eigen::Isometry) * s_->objects[kb]->getTransform();
  return std::max(lb, fcl::distance(rel.linear(), rel.translation(), I.shapes[ka].rss, I.shapes[kb].rss));
}

double CollisionQuery::shape_pair_distance(int ka, int kb, double rel_err, double at_least) const {
  const auto& I = world_->impl();
  // A mesh that is not convex against a hull: the hull's own triangles (mesh to mesh).
  const fcl::CollisionObjectd *oa = s_->objects[ka].get(), *ob = s_->objects[kb].get();
  auto triangles = [&](int k, const fcl::CollisionObjectd* o) {
    fcl::CollisionObjectd& m = *s_->mesh_objects[k];
    m.setTransform(o->getTransform());
    m.computeAABB();
    return &m;
  };
  if (I.shapes[ka].hull && I.shapes[kb].mesh_bvh) ob = triangles(kb, ob);
  if (I.shapes[kb].hull && I.shapes[ka].mesh_bvh) oa = triangles(ka, oa);
  return pair_distance(oa, ob, rel_err, at_least);
}

void CollisionQuery::clearances(const double* q, double* env, double* pair, double rel_err) {
  clearances_at_least(q, env, pair, rel_err, nullptr, nullptr);
}

void CollisionQuery::clearances_at_least(const double* q, double* env, double* pair, double rel_err,
                                         const double* enough_body, const double* enough_pair) {
  const CollisionWorld& w = *world_;
  const auto& I = w.impl();
  const int B = w.robot().n() + 1;
  std::fill(env, env + B, INFINITY);
  std::fill(pair, pair + w.self_pairs().size(), INFINITY);
  if (!w.active()) return;
  place(q);
  // Bounding spheres: |c_a − c_b| − r_a − r_b bounds the distance from below (the obstacles'
  // radii carry the clearance's padding, taken off here).
  auto sphere_gap = [&](int ka, const Eigen::Vector3d& c, double r) {
    return (s_->centre[ka] - c).norm() - I.shapes[ka].geom->aabb_radius - r;
  };
  if (!w.obstacles().empty())
    for (size_t k = 0; k < I.shapes.size(); ++k) {
      const int b = I.shapes[k].body;
      if (enough_body) {
        double lb = INFINITY;
        for (size_t j = 0; j < I.obstacle_centre.size(); ++j)
          lb = std::min(lb, sphere_gap(static_cast<int>(k), I.obstacle_centre[j], I.obstacle_radius[j] - w.clearance()));
        if (lb >= enough_body[b]) {
          env[b] = std::min(env[b], lb);
          continue;
        }
      }
      DistData h;
      h.rel_err = rel_err;
      I.manager.distance(s_->objects[k].get(), &h, dist_callback);
      env[b] = std::min(env[b], h.best);
    }
  // Per self pair, its shape pairs nearest bound first: the first measured gives the pair a
  // small distance early, which prunes the others (a mesh's traversal starts from it).
  auto& cand = s_->candidates;
  for (size_t p = 0; p < w.self_pairs().size(); ++p) {
    cand.clear();
    for (const auto& [ka, kb] : I.pair_shapes[p]) cand.push_back({lower_bound(ka, kb), static_cast<int>(p), ka, kb});
    std::sort(cand.begin(), cand.end(), [](const State::Candidate& x, const State::Candidate& y) { return x.lb < y.lb; });
    for (const auto& x : cand) {
      // What this shape pair must be measured below: the certificate's need, or the pair's
      // smallest distance so far (its other shape pairs): a shape pair whose bound reaches it
      // changes nothing, nor do the ones after it (farther bounds).
      const double need = enough_pair ? std::min(enough_pair[p], pair[p]) : pair[p];
      if (x.lb >= need) {
        pair[p] = std::min(pair[p], x.lb);
        break;
      }
      pair[p] = std::min(pair[p], shape_pair_distance(x.ka, x.kb, rel_err, need));
    }
  }
}

double CollisionQuery::distance(const double* q, Contact* c) {
  // Only the smallest distance is wanted: the shape pairs are measured in the order of their
  // lower bounds (bounding spheres, boxes, swept rectangles), each from the smallest distance
  // found so far (a mesh's traversal prunes every bounding volume beyond it), and the pairs
  // whose bound reaches it are not measured: they cannot be nearer.
  const CollisionWorld& w = *world_;
  double best = INFINITY;
  Contact bc;
  if (c) *c = bc;
  if (!w.active()) return best;
  place(q);
  const auto& I = w.impl();
  if (!w.obstacles().empty())
    for (size_t k = 0; k < I.shapes.size(); ++k) {
      DistData h;
      h.best = best;
      I.manager.distance(s_->objects[k].get(), &h, dist_callback);
      if (h.obstacle >= 0 && h.best < best) best = h.best, bc = Contact{I.shapes[k].body, h.obstacle, -1, best};
    }
  auto& cand = s_->candidates;
  cand.clear();
  for (size_t p = 0; p < w.self_pairs().size(); ++p)
    for (const auto& [ka, kb] : I.pair_shapes[p]) cand.push_back({lower_bound(ka, kb), static_cast<int>(p), ka, kb});
  std::sort(cand.begin(), cand.end(), [](const State::Candidate& x, const State::Candidate& y) { return x.lb < y.lb; });
  for (const auto& x : cand) {
    if (x.lb >= best || best <= 0) break;
    const double d = shape_pair_distance(x.ka, x.kb, 0, best);
    if (d < best) best = d, bc = Contact{w.self_pairs()[x.p].first, -1, w.self_pairs()[x.p].second, d};
  }
  if (c) *c = bc;
  return best;
}

}  // namespace freeswing
