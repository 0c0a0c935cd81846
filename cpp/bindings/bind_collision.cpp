// Collision checking (FCL): a world of the robot's link shapes and the obstacles, batched checks,
// distances and certified motion checks. Obstacles come as the scenario's YAML text.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <tuple>

#include "arrays.hpp"
#include "bindings.hpp"
#include "py_collision_world.hpp"
#include "freeswing/collision/collision_world.hpp"
#include "freeswing/pipeline/scenario.hpp"
#include "typed.hpp"

using namespace freeswing;
using namespace freeswing::py;

namespace {

// A shape as a dict on purpose: a drawing description (kind, pose, size/radius/length, mesh
// vertices) that the plots take like summary.json's obstacle objects, from a run or from a world.
pyb::dict shape_dict(const Shape& s) {
  pyb::dict d;
  d["kind"] = s.kind_name();
  d["pose"] = Eigen::Matrix4d(s.pose.matrix());
  if (s.kind == Shape::Kind::Box) d["size"] = s.size;
  if (s.kind != Shape::Kind::Box && s.kind != Shape::Kind::Mesh) d["radius"] = s.radius;
  if (s.kind == Shape::Kind::Cylinder || s.kind == Shape::Kind::Capsule) d["length"] = s.length;
  if (s.kind == Shape::Kind::Mesh) {
    d["file"] = s.source;
    d["convex"] = s.convex;
    pyb::array_t<double> v({static_cast<pyb::ssize_t>(s.vertices.size()), pyb::ssize_t(3)});
    for (size_t i = 0; i < s.vertices.size(); ++i)
      for (int a = 0; a < 3; ++a) v.mutable_at(i, a) = s.vertices[i](a);
    pyb::array_t<std::int32_t> t({static_cast<pyb::ssize_t>(s.triangles.size()), pyb::ssize_t(3)});
    for (size_t i = 0; i < s.triangles.size(); ++i)
      for (int a = 0; a < 3; ++a) t.mutable_at(i, a) = s.triangles[i][a];
    d["vertices"] = v;
    d["triangles"] = t;
  }
  Eigen::Vector3d lo, hi;
  s.bounds(lo, hi);
  d["bounds"] = std::vector<double>{lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
  return d;
}

// A contact or nearest pair, named for Python (the core's Contact holds indices).
struct NamedContact {
  std::string pair;                       // CollisionWorld::describe: "link L4 and obstacle truss"
  std::string link;                       // the robot body
  std::optional<std::string> obstacle;    // the obstacle's name, or None for a self pair
  std::optional<std::string> other_link;  // the other body of a self pair, or None
  double distance = INFINITY;             // m; <= 0 when the shapes overlap
};

std::optional<NamedContact> named(const CollisionWorld& w, const Contact& c) {
  if (!c.valid()) return std::nullopt;
  NamedContact n{w.describe(c), w.body_name(c.body), std::nullopt, std::nullopt, c.distance};
  if (c.obstacle >= 0) n.obstacle = w.obstacles()[c.obstacle].name;
  if (c.other >= 0) n.other_link = w.body_name(c.other);
  return n;
}

// A certified motion check with its contacts named (the core's MotionCheck plus the world's names).
struct NamedMotionCheck {
  bool ok = true;
  double time = NAN;
  std::optional<Eigen::VectorXd> q;
  std::optional<NamedContact> contact, closest;
  double min_distance = INFINITY, closest_time = NAN;
  std::int64_t checked = 0;
};

}  // namespace

void bind_collision(pybind11::module_& m) {
  auto mc = pyb::class_<MotionCheck>(m, "MotionCheck", "A certified motion check: ok, or when and where it first collides.");
  readonly(mc, FS_FIELD(MotionCheck, ok, "no contact along the whole motion"),
               FS_FIELD(MotionCheck, time, "s, when the first contact begins (NaN when ok)"),
               FS_FIELD(MotionCheck, q, "rad, that configuration (empty when ok)"),
               FS_FIELD(MotionCheck, min_distance, "m, smallest distance at the checked configurations"),
               FS_FIELD(MotionCheck, checked, "configurations checked (samples and refinements)"));
  typed(mc, {"ok", "time", "min_distance", "checked"});

  auto nc = pyb::class_<NamedContact>(m, "Contact", "A contact (or the nearest pair) of a CollisionWorld, named.");
  readonly(nc, FS_FIELD(NamedContact, pair, "the pair in words, e.g. 'link L4 and obstacle truss'"),
               FS_FIELD(NamedContact, link, "the robot body"),
               FS_FIELD(NamedContact, obstacle, "the obstacle's name (None: a self pair)"),
               FS_FIELD(NamedContact, other_link, "the other body of a self pair (None: an obstacle)"),
               FS_FIELD(NamedContact, distance, "m (<= 0 when the shapes overlap)"));
  typed(nc, {"pair", "distance"});

  auto nm = pyb::class_<NamedMotionCheck>(m, "WorldMotionCheck",
                                          "CollisionWorld.check_motion's answer: ok, or when and where the motion "
                                          "first collides, and its closest approach.");
  readonly(nm, FS_FIELD(NamedMotionCheck, ok, "no contact along the whole motion"),
               FS_FIELD(NamedMotionCheck, time, "s, when the first contact begins (NaN when ok)"),
               FS_FIELD(NamedMotionCheck, q, "rad, that configuration (None when ok)"),
               FS_FIELD(NamedMotionCheck, contact, "the first contact (None when ok)"),
               FS_FIELD(NamedMotionCheck, min_distance, "m, smallest distance at the checked configurations"),
               FS_FIELD(NamedMotionCheck, closest, "where min_distance was met (the first contact when not ok)"),
               FS_FIELD(NamedMotionCheck, closest_time, "s"),
               FS_FIELD(NamedMotionCheck, checked, "configurations checked (samples and refinements)"));
  typed(nm, {"ok", "time", "contact", "min_distance", "checked"});

  pyb::class_<PyWorld>(m, "CollisionWorld")
      .def(pyb::init([](const Robot& r, const std::string& obstacles_yaml, const std::string& source, bool self,
                        const std::vector<std::pair<std::string, std::string>>& allowed, double clearance,
                        const std::string& srdf, int matrix_samples, bool load_shapes) {
             auto w = std::make_unique<PyWorld>();
             w->robot = std::make_shared<Robot>(r);
             std::vector<Obstacle> obs;
             if (!obstacles_yaml.empty()) obs = obstacles_from_yaml(obstacles_yaml, source);
             CollisionSettings s;
             s.self = self;
             s.allowed_pairs = allowed;
             s.clearance = clearance;
             s.srdf = srdf;
             s.matrix_samples = matrix_samples;
             s.load_shapes = load_shapes;
             w->world = std::make_unique<CollisionWorld>(*w->robot, std::move(obs), s);
             return w;
           }),
           pyb::arg("robot"), pyb::arg("obstacles_yaml") = "", pyb::arg("source") = "obstacles",
           pyb::arg("self_collision") = true, pyb::arg("allowed_pairs") = std::vector<std::pair<std::string, std::string>>{},
           pyb::arg("clearance") = 0.0, pyb::arg("srdf") = "", pyb::arg("matrix_samples") = 10000,
           pyb::arg("load_shapes") = false)
      .def_static(
          "from_scenario",
          [](const std::filesystem::path& path, const std::filesystem::path& data_dir) {
            const Scenario s = load_scenario(path.string(), data_dir.string());
            auto w = std::make_unique<PyWorld>();
            w->robot = std::make_shared<Robot>(Robot::from_file(s.robot_path, s.robot_chain));
            w->world = std::make_unique<CollisionWorld>(*w->robot, s.obstacles, s.collision);
            return w;
          },
          pyb::arg("scenario"), pyb::arg("data_dir") = "",
          "The world of a scenario file: its robot, `obstacles:` and `collision:` settings.")
      .def_property_readonly("robot", [](const PyWorld& w) { return *w.robot; })
      .def_property_readonly(
          "bodies",
          [](const PyWorld& w) {
            pyb::list bodies;
            for (size_t b = 0; b < w.world->bodies().size(); ++b) {
              pyb::dict d;
              d["name"] = w.world->body_name(static_cast<int>(b));
              pyb::list shapes;
              for (size_t i = 0; i < w.world->bodies()[b].size(); ++i) {
                pyb::dict sd = shape_dict(w.world->bodies()[b][i]);
                sd["link"] = w.world->shape_links()[b][i];
                shapes.append(sd);
              }
              d["shapes"] = shapes;
              bodies.append(d);
            }
            return bodies;
          },
          "The robot's shapes per body (0 = base, i = the link joint i moves), posed in the body's "
          "frame just after Rz(q_i) (the base's in the base frame).")
      .def_property_readonly("active", [](const PyWorld& w) { return w.world->active(); })
      .def_property_readonly(
          "allowed_pairs",
          [](const PyWorld& w) {
            std::vector<std::tuple<std::string, std::string, std::string>> v;
            for (const auto& p : w.world->allowed_pairs()) v.emplace_back(p.link1, p.link2, p.reason);
            return v;
          },
          "Link pairs never checked, (link1, link2, reason): adjacent, default, always, never, srdf: ..., user.")
      .def_property_readonly("matrix_source", [](const PyWorld& w) { return w.world->matrix_source(); },
                             "Where the allowed matrix came from: srdf, sampled, cache, or '' (none).")
      .def_property_readonly("clearance", [](const PyWorld& w) { return w.world->clearance(); })
      .def_property_readonly("self_pairs",
                             [](const PyWorld& w) {
                               std::vector<std::pair<std::string, std::string>> p;
                               for (auto [a, b] : w.world->self_pairs())
                                 p.emplace_back(w.world->body_name(a), w.world->body_name(b));
                               return p;
                             })
      .def_property_readonly("obstacles",
                             [](const PyWorld& w) {
                               pyb::list l;
                               for (const Obstacle& o : w.world->obstacles()) {
                                 pyb::dict d = shape_dict(o.shape);
                                 d["name"] = o.name;
                                 l.append(d);
                               }
                               return l;
                             })
      .def(
          "collides",
          [](PyWorld& w, const pyb::object& q) -> pyb::object {
            Batch b = as_batch(q, w.robot->n(), "q");
            std::vector<std::uint8_t> out(b.N);
            {
              pyb::gil_scoped_release nogil;
              const int n = w.robot->n();
#pragma omp parallel if (b.N > 1)  // one configuration: no thread start-up
              {
                CollisionQuery cq(*w.world);
#pragma omp for schedule(static)
                for (std::int64_t k = 0; k < b.N; ++k) out[k] = cq.collides(b.data() + k * n);
              }
            }
            if (b.single) return pyb::bool_(out[0]);
            pyb::array_t<bool> a(b.N);
            for (std::int64_t k = 0; k < b.N; ++k) a.mutable_at(k) = out[k];
            return a;
          },
          pyb::arg("q"), "Whether each configuration ((n,) or (N, n), rad) collides (parallel).")
      .def(
          "distance",
          [](PyWorld& w, const pyb::object& q) -> pyb::object {
            Batch b = as_batch(q, w.robot->n(), "q");
            DArray out(std::vector<pyb::ssize_t>{static_cast<pyb::ssize_t>(b.N)});
            double* o = out.mutable_data();
            {
              pyb::gil_scoped_release nogil;
              const int n = w.robot->n();
#pragma omp parallel if (b.N > 1)
              {
                CollisionQuery cq(*w.world);
#pragma omp for schedule(static)
                for (std::int64_t k = 0; k < b.N; ++k) o[k] = cq.distance(b.data() + k * n);
              }
            }
            if (b.single) return pyb::float_(o[0]);
            return std::move(out);
          },
          pyb::arg("q"), "Smallest distance (m) between checked pairs per configuration (0 = overlap).")
      .def(
          "pair_distances",
          [](PyWorld& w, const pyb::object& q) -> pyb::object {
            Batch b = as_batch(q, w.robot->n(), "q");
            const auto P = static_cast<pyb::ssize_t>(w.world->self_pairs().size());
            DArray out(std::vector<pyb::ssize_t>{static_cast<pyb::ssize_t>(b.N), P});
            double* o = out.mutable_data();
            {
              pyb::gil_scoped_release nogil;
              const int n = w.robot->n();
              CollisionQuery cq(*w.world);
              std::vector<double> env(n + 1);
              for (std::int64_t k = 0; k < b.N; ++k) cq.clearances(b.data() + k * n, env.data(), o + k * P);
            }
            if (b.single) return out.attr("reshape")(P);
            return std::move(out);
          },
          pyb::arg("q"),
          "Each self pair's distance (m, 0 = overlap) in self_pairs order, per configuration ((n,) "
          "or (N, n), rad): every pair measured, as the motion check's certificates use them "
          "(distance() measures only the nearest).")
      .def(
          "contact",
          [](PyWorld& w, const Eigen::VectorXd& q) {
            w.robot->check_q(q);
            CollisionQuery cq(*w.world);
            Contact c;
            if (!cq.collides(q.data(), &c)) return std::optional<NamedContact>();
            return named(*w.world, c);
          },
          pyb::arg("q"), "The first contact found at q (a Contact naming the pair), or None.")
      .def(
          "nearest",
          [](PyWorld& w, const Eigen::VectorXd& q) {
            w.robot->check_q(q);
            CollisionQuery cq(*w.world);
            Contact c;
            cq.distance(q.data(), &c);
            return named(*w.world, c);
          },
          pyb::arg("q"), "The nearest checked pair at q and its distance (a Contact), or None.")
      .def(
          "check_motion",
          [](PyWorld& w, const std::vector<double>& t, const pyb::object& Q) {
            Batch b = as_batch(Q, w.robot->n(), "Q");
            require(t.empty() || static_cast<std::int64_t>(t.size()) == b.N, "t: one time per configuration");
            std::vector<Eigen::VectorXd> qs;
            for (std::int64_t k = 0; k < b.N; ++k)
              qs.push_back(Eigen::Map<const Eigen::VectorXd>(b.data() + k * w.robot->n(), w.robot->n()));
            MotionCheck r;
            {
              pyb::gil_scoped_release nogil;
              r = check_motion(*w.world, t, qs);
            }
            NamedMotionCheck out;
            out.ok = r.ok, out.time = r.time, out.min_distance = r.min_distance, out.closest_time = r.closest_time;
            out.checked = r.checked;
            if (r.q.size()) out.q = r.q;
            out.contact = named(*w.world, r.contact);
            out.closest = named(*w.world, r.closest);
            return out;
          },
          pyb::arg("t"), pyb::arg("Q"),
          "Certified check of the joint-space motion through the rows of Q (straight segments): "
          "ok, the first contact's time, pair and configuration, the smallest distance met at the "
          "checked configurations and where (closest, closest_time).");
}
