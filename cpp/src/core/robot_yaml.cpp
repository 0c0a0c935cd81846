// Robot from a YAML DH file. Every field is checked and an error names the file and the field.
//
//   name: ssrms_bupt
//   convention: standard          # standard | modified (Craig) DH
//   base: {xyz: [0,0,0], rpy_deg: [0,0,0]}   # optional
//   tool: {xyz: [0,0,0], rpy_deg: [0,0,0]}   # optional, after the last DH frame
//   joints:
//     - {offset_deg: 0, d: 0.5, a: 0, alpha_deg: 90, limits_deg: [-180, 180],
//        max_velocity_deg_s: 4, max_acceleration_deg_s2: 1, max_torque_nm: 2332,
//        mass: 42.5, com: [0, -0.25, 0], inertia: [0.8854, 0.0531, 0.8854],
//        brake_torque_nm: 3000,         # optional: the torque its brake holds (checked once braked)
//        collision: {radius: 0.2}}      # optional: a capsule from DH frame i-1 to frame i
//
// Angles take a `_deg` key or the plain key in radians. inertia: [ixx, iyy, izz] (diagonal),
// [ixx, iyy, izz, ixy, ixz, iyz] or a 3×3 list, about the COM in DH frame i.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "core/input_file.hpp"
#include "freeswing/core/robot.hpp"
#include "freeswing/core/robot_format.hpp"
#include "freeswing/core/units.hpp"
#include "core/transforms.hpp"

namespace freeswing {

namespace {

using Ctx = detail::InputFields;

// A number of magnitude <= cap (caps.hpp: lengths, masses).
double bounded(const YAML::Node& v, const Ctx& c, const std::string& field, double cap, const char* unit) {
  const double x = c.num(v, field);
  if (std::abs(x) > cap) {
    char b[64];
    std::snprintf(b, sizeof b, "magnitude above the cap of %g %s", cap, unit);
    c.fail(field, b);
  }
  return x;
}

std::string as_string(const YAML::Node& v, const Ctx& c, const std::string& field) {
  if (!v.IsScalar()) c.fail(field, "expected a string");
  return v.Scalar();
}

std::vector<double> as_list(const YAML::Node& v, const Ctx& c, const std::string& field) {
  if (!v.IsSequence()) c.fail(field, "expected a list of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < v.size(); ++i)
    out.push_back(c.num(v[i], field + "[" + std::to_string(i) + "]"));
  return out;
}

Eigen::Vector3d as_vec3(const YAML::Node& v, const Ctx& c, const std::string& field, double cap = 1e300) {
  auto l = as_list(v, c, field);
  if (l.size() != 3) c.fail(field, "expected 3 numbers, got " + std::to_string(l.size()));
  for (int i = 0; i < 3; ++i)
    if (std::abs(l[i]) > cap) c.fail(field, "magnitude above the cap of " + std::to_string(int(cap)));
  return {l[0], l[1], l[2]};
}

// Reads `key_deg` (degrees) or `key` (radians); exactly one may be present.
bool angle(const YAML::Node& m, const std::string& key, const Ctx& c, const std::string& where,
           double& out) {
  const bool has_deg = bool(m[key + "_deg"]), has_rad = bool(m[key]);
  if (has_deg && has_rad) c.fail(where + key, "give either '" + key + "' or '" + key + "_deg'");
  if (has_deg) out = c.num(m[key + "_deg"], where + key + "_deg") * kRadPerDeg;
  if (has_rad) out = c.num(m[key], where + key);
  return has_deg || has_rad;
}

void check_keys(const YAML::Node& m, const std::set<std::string>& allowed, const Ctx& c,
                const std::string& where) {
  for (auto it = m.begin(); it != m.end(); ++it) {
    if (!it->first.IsScalar()) c.fail(where.empty() ? "(top level)" : where, "a key must be a plain name");
    const std::string k = it->first.Scalar();
    if (!allowed.count(k)) c.fail(where + k, "unknown field");
  }
}

Eigen::Isometry3d frame(const YAML::Node& m, const Ctx& c, const std::string& where) {
  if (!m.IsMap()) c.fail(where, "expected a map with xyz and rpy/rpy_deg");
  check_keys(m, {"xyz", "rpy", "rpy_deg", "rotation"}, c, where + ".");
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), r = Eigen::Vector3d::Zero();
  if (m["xyz"]) xyz = as_vec3(m["xyz"], c, where + ".xyz", caps::kLength);
  if (m["rpy"] && m["rpy_deg"]) c.fail(where + ".rpy", "give either 'rpy' or 'rpy_deg'");
  if (m["rpy"]) r = as_vec3(m["rpy"], c, where + ".rpy");
  if (m["rpy_deg"]) r = as_vec3(m["rpy_deg"], c, where + ".rpy_deg") * kRadPerDeg;
  Eigen::Isometry3d T = xyz_rpy(xyz, r);
  if (m["rotation"]) {  // a 3×3 rotation matrix, rows
    if (m["rpy"] || m["rpy_deg"]) c.fail(where + ".rotation", "give either rotation or rpy");
    const YAML::Node R = m["rotation"];
    if (!R.IsSequence() || R.size() != 3) c.fail(where + ".rotation", "expected 3 rows of 3 numbers");
    Eigen::Matrix3d M;
    for (int i = 0; i < 3; ++i) {
      auto row = as_list(R[i], c, where + ".rotation[" + std::to_string(i) + "]");
      if (row.size() != 3) c.fail(where + ".rotation", "expected 3 rows of 3 numbers");
      for (int k = 0; k < 3; ++k) M(i, k) = row[k];
    }
    if ((M * M.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
        M.determinant() < 0)
      c.fail(where + ".rotation", "not a rotation matrix (orthonormal, det +1)");
    T.linear() = M;
  }
  return T;
}

Eigen::Matrix3d inertia(const YAML::Node& v, const Ctx& c, const std::string& field) {
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  if (v.IsSequence() && v.size() == 3 && v[0].IsSequence()) {
    for (int r = 0; r < 3; ++r) {
      auto row = as_list(v[r], c, field + "[" + std::to_string(r) + "]");
      if (row.size() != 3) c.fail(field, "a 3x3 inertia needs 3 rows of 3 numbers");
      for (int k = 0; k < 3; ++k) I(r, k) = row[k];
    }
    if (I.cwiseAbs().maxCoeff() > caps::kMass) c.fail(field, "magnitude above the cap of 1e9 kg m^2");
    return I;
  }
  auto l = as_list(v, c, field);
  for (double x : l)
    if (std::abs(x) > caps::kMass) c.fail(field, "magnitude above the cap of 1e9 kg m^2");
  if (l.size() == 3) {
    I.diagonal() << l[0], l[1], l[2];
  } else if (l.size() == 6) {
    I << l[0], l[3], l[4], l[3], l[1], l[5], l[4], l[5], l[2];
  } else {
    c.fail(field, "expected [ixx, iyy, izz], [ixx, iyy, izz, ixy, ixz, iyz] or a 3x3 list");
  }
  return I;
}

}  // namespace

namespace {
Robot read_yaml(const std::string& path);
}  // namespace

Robot Robot::from_yaml(const std::string& path) {
  try {
    return read_yaml(path);
  } catch (const YAML::Exception& e) {  // a conversion the field checks did not foresee
    throw InputError(path + ": " + e.what());
  }
}

namespace {

Robot read_yaml(const std::string& path) {
  Ctx c{path};
  const YAML::Node root = detail::load_yaml_file(path, "robot");
  if (!root.IsMap()) throw InputError(path + ": expected a YAML map at the top level");
  check_keys(root, {"name", "convention", "base", "tool", "joints", "description", "source"}, c,
             "");
  const std::string name = root["name"] ? as_string(root["name"], c, "name") : "robot";
  std::string conv = root["convention"] ? as_string(root["convention"], c, "convention") : "standard";
  if (conv != "standard" && conv != "modified")
    c.fail("convention", "must be 'standard' or 'modified', got '" + conv + "'");
  Eigen::Isometry3d base = root["base"] ? frame(root["base"], c, "base")
                                        : Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tool = root["tool"] ? frame(root["tool"], c, "tool")
                                        : Eigen::Isometry3d::Identity();
  const YAML::Node js = root["joints"];
  if (!js || !js.IsSequence() || js.size() == 0)
    c.fail("joints", "expected a non-empty list of joints");

  if (js.size() > static_cast<size_t>(kMaxJoints))  // before any per-joint work
    c.fail("joints", std::to_string(js.size()) + " joints; at most " + std::to_string(kMaxJoints) + " are supported");
  const int n = static_cast<int>(js.size());
  std::vector<Joint> joints(n);
  std::vector<LinkInertia> links(n);
  std::vector<double> off(n, 0.0), d(n, 0.0), a(n, 0.0), al(n, 0.0);
  std::vector<double> radius(n, -1.0);  // capsule radius per link, < 0 = none
  for (int i = 0; i < n; ++i) {
    const YAML::Node j = js[i];
    const std::string w = "joints[" + std::to_string(i) + "] (J" + std::to_string(i + 1) + ").";
    if (!j.IsMap()) c.fail(w, "expected a map");
    check_keys(j,
               {"name", "offset", "offset_deg", "d", "a", "alpha", "alpha_deg", "limits",
                "limits_deg", "max_velocity", "max_velocity_deg_s", "max_acceleration",
                "max_acceleration_deg_s2", "max_torque_nm", "brake_torque_nm", "mass", "com", "inertia", "collision"},
               c, w);
    joints[i].name = "J" + std::to_string(i + 1);
    if (j["name"]) joints[i].label = as_string(j["name"], c, w + "name");
    angle(j, "offset", c, w, off[i]);
    if (!j["d"]) c.fail(w + "d", "missing");
    if (!j["a"]) c.fail(w + "a", "missing");
    d[i] = bounded(j["d"], c, w + "d", caps::kLength, "m");
    a[i] = bounded(j["a"], c, w + "a", caps::kLength, "m");
    if (!angle(j, "alpha", c, w, al[i])) c.fail(w + "alpha_deg", "missing");
    if (j["limits"] && j["limits_deg"]) c.fail(w + "limits", "give either limits or limits_deg");
    if (j["limits"] || j["limits_deg"]) {
      const bool deg = bool(j["limits_deg"]);
      const std::string f = w + (deg ? "limits_deg" : "limits");
      auto l = as_list(deg ? j["limits_deg"] : j["limits"], c, f);
      if (l.size() != 2) c.fail(f, "expected [lower, upper]");
      joints[i].lower = l[0] * (deg ? kRadPerDeg : 1.0);
      joints[i].upper = l[1] * (deg ? kRadPerDeg : 1.0);
      if (!(joints[i].lower < joints[i].upper)) c.fail(f, "lower must be below upper");
    }
    double v = 0;
    if (angle(j, "max_velocity", c, w, v)) joints[i].max_velocity = v;
    if (j["max_velocity_deg_s"]) joints[i].max_velocity = c.num(j["max_velocity_deg_s"], w + "max_velocity_deg_s") * kRadPerDeg;
    if (j["max_acceleration"]) joints[i].max_acceleration = c.num(j["max_acceleration"], w + "max_acceleration");
    if (j["max_acceleration_deg_s2"]) joints[i].max_acceleration = c.num(j["max_acceleration_deg_s2"], w + "max_acceleration_deg_s2") * kRadPerDeg;
    if (j["max_torque_nm"]) joints[i].max_torque = c.num(j["max_torque_nm"], w + "max_torque_nm");
    if (joints[i].max_velocity < 0 || joints[i].max_acceleration < 0 || joints[i].max_torque < 0)
      c.fail(w + "max_*", "speed, acceleration and torque limits must be >= 0");
    if (j["brake_torque_nm"]) {  // absent: the brake's holding torque is not checked
      joints[i].brake_torque = c.num(j["brake_torque_nm"], w + "brake_torque_nm");
      if (!(joints[i].brake_torque > 0)) c.fail(w + "brake_torque_nm", "must be > 0 (N m; leave it out where unknown)");
    }
    if (j["mass"]) {
      links[i].mass = bounded(j["mass"], c, w + "mass", caps::kMass, "kg");
      if (links[i].mass < 0) c.fail(w + "mass", "must be >= 0");
    }
    if (j["com"]) links[i].com = as_vec3(j["com"], c, w + "com", caps::kLength);
    if (j["inertia"]) links[i].inertia = inertia(j["inertia"], c, w + "inertia");
    if (const YAML::Node col = j["collision"]) {
      if (!col.IsMap()) c.fail(w + "collision", "expected a map {radius: R}");
      check_keys(col, {"radius"}, c, w + "collision.");
      if (!col["radius"]) c.fail(w + "collision.radius", "missing");
      radius[i] = c.num(col["radius"], w + "collision.radius");
      if (!(radius[i] > 0)) c.fail(w + "collision.radius", "must be > 0 (m)");
    }
  }

  std::vector<Eigen::Isometry3d> after(n), body(n);
  Eigen::Isometry3d P0 = base;
  if (conv == "standard") {
    for (int i = 0; i < n; ++i) body[i] = after[i] = dh_standard(off[i], d[i], a[i], al[i]);
    after[n - 1] = after[n - 1] * tool;
  } else {
    // Craig: T_i = Rx(α_{i-1})·Tx(a_{i-1})·Rz(q_i + offset_i)·Tz(d_i); row i holds α_{i-1}, a_{i-1}.
    P0 = base * rot_x(al[0]) * trans(a[0], 0, 0);
    for (int i = 0; i < n; ++i) {
      body[i] = rot_z(off[i]) * trans(0, 0, d[i]);
      after[i] = body[i] * (i + 1 < n ? rot_x(al[i + 1]) * trans(a[i + 1], 0, 0) : tool);
    }
  }
  try {
    Robot r(name, P0, after, body, links, joints);
    // Link i's capsule joins the origins of joint frames i-1 and i (both fixed in link i); it is
    // stored in body frame i like a URDF shape.
    std::vector<std::vector<CollisionShape>> shapes(n + 1);
    for (int i = 0; i < n; ++i) {
      if (!(radius[i] > 0)) continue;
      const Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = after[i].translation();  // after-Rz frame
      CollisionShape c;
      c.type = CollisionShape::Type::Capsule;
      c.link = "L" + std::to_string(i + 1);
      c.size = Eigen::Vector3d(radius[i], (b - a).norm(), 0);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      if (c.size(1) > 1e-12)
        T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized()).toRotationMatrix();
      T.translation() = 0.5 * (a + b);
      c.pose = body[i].inverse() * T;
      shapes[i + 1].push_back(c);
    }
    r.set_source(path, {}, shapes);
    return r;
  } catch (const InputError& e) {
    const std::string m = e.what();
    throw InputError(m.rfind(path, 0) == 0 ? m : path + ": " + m);
  }
}

}  // namespace

RobotFormat yaml_robot_format() {
  RobotFormat f;
  f.name = "yaml";
  f.description = "freeswing's DH file: one chain, its joints' limits and the links' inertia";
  f.extensions = {".yaml", ".yml"};
  f.load = [](const std::string& path, const ChainSelection&) { return Robot::from_yaml(path); };
  return f;
}

}  // namespace freeswing
