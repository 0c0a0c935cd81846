// Obstacles and collision settings of a scenario, from YAML (see obstacles_yaml.hpp).
#include "collision/obstacles_yaml.hpp"

#include <cmath>
#include <filesystem>
#include <set>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/units.hpp"
#include "core/input_file.hpp"
#include "core/transforms.hpp"

namespace freeswing {

namespace {

struct In : detail::InputFields {
  void keys(const YAML::Node& n, const std::set<std::string>& allowed, const std::string& f) const {
    if (!n.IsMap()) fail(f, "expected a map");
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) fail(f, "a key must be a plain name");
      const std::string k = escape_invalid_utf8(it->first.Scalar());
      if (!allowed.count(k)) {
        std::string all;
        for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
        fail(f + "." + k, "unknown field (expected one of: " + all + ")");
      }
    }
  }
  double length(const YAML::Node& v, const std::string& f) const {
    const double x = num(v, f);
    if (std::abs(x) > caps::kLength) fail(f, "magnitude above the cap of 1e4 m");
    return x;
  }
  std::string name(const YAML::Node& v, const std::string& f) const {
    if (!v.IsScalar()) fail(f, "expected a name");
    return escape_invalid_utf8(v.Scalar());  // names reach JSON and Python strings
  }
  double positive(const YAML::Node& v, const std::string& f) const {
    const double x = length(v, f);
    if (!(x > 0)) fail(f, "must be > 0 (m)");
    return x;
  }
  Eigen::Vector3d vec3(const YAML::Node& v, const std::string& f) const {
    if (!v) fail(f, "missing");
    if (!v.IsSequence() || v.size() != 3) fail(f, "expected 3 numbers");
    return {length(v[0], f + "[0]"), length(v[1], f + "[1]"), length(v[2], f + "[2]")};
  }
  Eigen::Matrix3d rotation(const YAML::Node& n, const std::string& f) const {
    if (!n["rpy_deg"]) return Eigen::Matrix3d::Identity();
    const Eigen::Vector3d r = vec3(n["rpy_deg"], f + ".rpy_deg") * kRadPerDeg;
    return rpy(r.x(), r.y(), r.z());
  }
};

Eigen::Isometry3d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

}  // namespace

std::vector<Obstacle> parse_obstacles(const YAML::Node& list, const std::string& file, const std::string& field) {
  In in{{file}};
  std::vector<Obstacle> out;
  if (!list || list.IsNull()) return out;
  if (!list.IsSequence()) in.fail(field, "expected a list of obstacles ({name, box: {center, size}}, ...)");
  const std::filesystem::path dir = std::filesystem::path(file).parent_path();
  std::set<std::string> names;
  for (size_t k = 0; k < list.size(); ++k) {
    const YAML::Node o = list[k];
    const std::string w = field + "[" + std::to_string(k) + "]";
    in.keys(o, {"name", "box", "sphere", "cylinder", "capsule", "mesh"}, w);
    Obstacle ob;
    ob.name = o["name"] ? in.name(o["name"], w + ".name") : "obstacle" + std::to_string(k + 1);
    if (!names.insert(ob.name).second) in.fail(w + ".name", "'" + ob.name + "' is used by another obstacle");
    int kinds = 0;
    for (const char* kind : {"box", "sphere", "cylinder", "capsule", "mesh"}) kinds += bool(o[kind]);
    if (kinds != 1) in.fail(w, "give exactly one shape: box, sphere, cylinder, capsule or mesh");
    if (const YAML::Node b = o["box"]) {
      in.keys(b, {"center", "size", "rpy_deg"}, w + ".box");
      const Eigen::Vector3d size = in.vec3(b["size"], w + ".box.size");
      for (int a = 0; a < 3; ++a)
        if (!(size(a) > 0)) in.fail(w + ".box.size", "every side must be > 0 (m)");
      ob.shape = Shape::box(size, pose(in.rotation(b, w + ".box"), in.vec3(b["center"], w + ".box.center")));
    } else if (const YAML::Node s = o["sphere"]) {
      in.keys(s, {"center", "radius"}, w + ".sphere");
      ob.shape = Shape::sphere(in.positive(s["radius"], w + ".sphere.radius"), in.vec3(s["center"], w + ".sphere.center"));
    } else if (const YAML::Node c = o["cylinder"]) {
      in.keys(c, {"center", "radius", "length", "axis"}, w + ".cylinder");
      Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
      if (c["axis"]) {
        axis = in.vec3(c["axis"], w + ".cylinder.axis");
        if (!(axis.norm() > 1e-12)) in.fail(w + ".cylinder.axis", "must not be zero");
        axis.normalize();
      }
      const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
      ob.shape = Shape::cylinder(in.positive(c["radius"], w + ".cylinder.radius"),
                                 in.positive(c["length"], w + ".cylinder.length"),
                                 pose(R, in.vec3(c["center"], w + ".cylinder.center")));
    } else if (const YAML::Node c = o["capsule"]) {
      in.keys(c, {"from", "to", "radius"}, w + ".capsule");
      ob.shape = Shape::capsule(in.vec3(c["from"], w + ".capsule.from"), in.vec3(c["to"], w + ".capsule.to"),
                                in.positive(c["radius"], w + ".capsule.radius"));
    } else {
      const YAML::Node m = o["mesh"];
      in.keys(m, {"file", "scale", "xyz", "rpy_deg"}, w + ".mesh");
      if (!m["file"] || !m["file"].IsScalar()) in.fail(w + ".mesh.file", "missing (a mesh file, e.g. module.stl)");
      std::filesystem::path f = m["file"].Scalar();
      if (f.is_relative() && !dir.empty()) f = dir / f;
      Eigen::Vector3d scale = Eigen::Vector3d::Ones();
      if (const YAML::Node s = m["scale"]) {
        if (s.IsSequence()) scale = in.vec3(s, w + ".mesh.scale");
        else scale.setConstant(in.length(s, w + ".mesh.scale"));
        if (!(scale.array() > 0).all()) in.fail(w + ".mesh.scale", "must be > 0");
      }
      const Eigen::Vector3d xyz = m["xyz"] ? in.vec3(m["xyz"], w + ".mesh.xyz") : Eigen::Vector3d::Zero();
      ob.shape = Shape::mesh(f.lexically_normal().string(), scale, pose(in.rotation(m, w + ".mesh"), xyz),
                             file + ": field '" + w + ".mesh.file'");
    }
    out.push_back(std::move(ob));
  }
  return out;
}

std::vector<Obstacle> obstacles_from_yaml(const std::string& text, const std::string& source) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": not valid YAML: " + e.what());
  }
  return parse_obstacles(n, source);
}

CollisionSettings parse_collision_settings(const YAML::Node& n, const std::string& file, const std::string& field) {
  In in{{file}};
  CollisionSettings s;
  if (!n || n.IsNull()) return s;
  in.keys(n, {"self", "allowed_pairs", "clearance", "matrix_samples"}, field);
  if (n["matrix_samples"]) {
    const double v = in.num(n["matrix_samples"], field + ".matrix_samples");
    if (!(v >= 0 && v <= 1e7) || v != std::floor(v)) in.fail(field + ".matrix_samples", "expected a whole number in 0..10000000");
    s.matrix_samples = static_cast<int>(v);
  }
  if (n["self"]) {
    try {
      s.self = n["self"].as<bool>();
    } catch (const YAML::Exception&) {
      in.fail(field + ".self", "expected true or false");
    }
  }
  if (n["clearance"]) {
    s.clearance = in.length(n["clearance"], field + ".clearance");
    if (s.clearance < 0) in.fail(field + ".clearance", "must be >= 0 (m)");
  }
  if (const YAML::Node p = n["allowed_pairs"]) {
    if (!p.IsSequence()) in.fail(field + ".allowed_pairs", "expected a list of link pairs [[L1, L3], ...]");
    for (size_t k = 0; k < p.size(); ++k) {
      const std::string f = field + ".allowed_pairs[" + std::to_string(k) + "]";
      if (!p[k].IsSequence() || p[k].size() != 2 || !p[k][0].IsScalar() || !p[k][1].IsScalar())
        in.fail(f, "expected a pair of link names [La, Lb]");
      s.allowed_pairs.emplace_back(escape_invalid_utf8(p[k][0].Scalar()), escape_invalid_utf8(p[k][1].Scalar()));
    }
  }
  return s;
}

}  // namespace freeswing
