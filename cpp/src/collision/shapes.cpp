// Collision shapes: constructors, bounds, and triangle meshes read with assimp.
#include "freeswing/collision/shapes.hpp"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "core/input_file.hpp"

namespace freeswing {

Shape Shape::box(const Eigen::Vector3d& size, const Eigen::Isometry3d& pose) {
  Shape s;
  s.kind = Kind::Box;
  s.size = size;
  s.pose = pose;
  return s;
}

Shape Shape::sphere(double radius, const Eigen::Vector3d& center) {
  Shape s;
  s.kind = Kind::Sphere;
  s.radius = radius;
  s.pose.translation() = center;
  return s;
}

Shape Shape::cylinder(double radius, double length, const Eigen::Isometry3d& pose) {
  Shape s;
  s.kind = Kind::Cylinder;
  s.radius = radius;
  s.length = length;
  s.pose = pose;
  return s;
}

Shape Shape::capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
  const double L = (b - a).norm();
  if (L < 1e-12) return sphere(radius, 0.5 * (a + b));
  Shape s;
  s.kind = Kind::Capsule;
  s.radius = radius;
  s.length = L;
  s.pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a) / L).toRotationMatrix();
  s.pose.translation() = 0.5 * (a + b);
  return s;
}

Shape Shape::mesh(const std::string& file, const Eigen::Vector3d& scale, const Eigen::Isometry3d& pose,
                  const std::string& what) {
  // Read through the one input-file reader (regular files only, size cap, read deadline), then
  // parsed from memory: assimp never opens the path itself (a FIFO or /proc/kmsg would block it).
  std::string bytes, why;
  bool missing = false;
  if (!detail::read_regular_file(file, caps::kMeshBytes, bytes, why, missing))
    throw InputError(what + ": mesh file '" + file + "' " + why);
  std::string ext = std::filesystem::path(file).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  Assimp::Importer imp;
  // Vertices as authored, z up as in the URDF: assimp would turn a Collada file's Z_UP scene
  // into its own Y_UP convention (a rotation on the root node). MoveIt (geometric_shapes) and
  // coal read them so; Baxter's torso and pedestal are such files. Unit scaling still applies.
  imp.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* sc = imp.ReadFileFromMemory(bytes.data(), bytes.size(),
                                             aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                 aiProcess_PreTransformVertices,
                                             ext.c_str());
  if (!sc || !sc->mRootNode)
    throw InputError(what + ": cannot read mesh '" + file + "' (" + imp.GetErrorString() + ")");
  Shape s;
  s.kind = Kind::Mesh;
  s.pose = pose;
  s.source = file;
  for (unsigned m = 0; m < sc->mNumMeshes; ++m) {
    const aiMesh* me = sc->mMeshes[m];
    const int base = static_cast<int>(s.vertices.size());
    for (unsigned v = 0; v < me->mNumVertices; ++v) {
      const aiVector3D& p = me->mVertices[v];
      s.vertices.emplace_back(scale.x() * p.x, scale.y() * p.y, scale.z() * p.z);
    }
    for (unsigned f = 0; f < me->mNumFaces; ++f) {
      const aiFace& fa = me->mFaces[f];
      if (fa.mNumIndices != 3) continue;  // points and lines carry no volume
      s.triangles.push_back({base + int(fa.mIndices[0]), base + int(fa.mIndices[1]), base + int(fa.mIndices[2])});
    }
  }
  if (s.triangles.empty()) throw InputError(what + ": mesh '" + file + "' has no triangles");
  for (const auto& v : s.vertices)
    if (!v.allFinite()) throw InputError(what + ": mesh '" + file + "' has non-finite vertices");
  return s;
}

const char* Shape::kind_name() const {
  switch (kind) {
    case Kind::Box: return "box";
    case Kind::Sphere: return "sphere";
    case Kind::Cylinder: return "cylinder";
    case Kind::Capsule: return "capsule";
    default: return "mesh";
  }
}

double Shape::reach() const {
  const double c = pose.translation().norm();
  switch (kind) {
    case Kind::Box: return c + 0.5 * size.norm();
    case Kind::Sphere: return c + radius;
    case Kind::Cylinder: return c + std::hypot(radius, 0.5 * length);
    case Kind::Capsule: return c + 0.5 * length + radius;
    default: {
      double r = 0;
      for (const auto& v : vertices) r = std::max(r, (pose * v).norm());
      return r;
    }
  }
}

void Shape::bounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const {
  const Eigen::Matrix3d R = pose.linear();
  const Eigen::Vector3d t = pose.translation();
  Eigen::Vector3d half;
  switch (kind) {
    case Kind::Box: half = R.cwiseAbs() * (0.5 * size); break;
    case Kind::Sphere: half.setConstant(radius); break;
    case Kind::Cylinder:
    case Kind::Capsule: {
      // Disc (or hemisphere cap) extent plus the axis half-length, per world axis.
      const Eigen::Vector3d ax = R.col(2);
      const double cap = kind == Kind::Capsule ? 0.0 : 1.0;
      for (int a = 0; a < 3; ++a)
        half(a) = 0.5 * length * std::abs(ax(a)) +
                  radius * (cap ? std::sqrt(std::max(0.0, 1 - ax(a) * ax(a))) : 1.0);
      break;
    }
    default: {
      if (vertices.empty() && bounds_lo_as_read.allFinite()) {  // read back without its triangles
        lo = bounds_lo_as_read, hi = bounds_hi_as_read;
        return;
      }
      lo.setConstant(INFINITY), hi.setConstant(-INFINITY);
      for (const auto& v : vertices) {
        const Eigen::Vector3d p = pose * v;
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      }
      return;
    }
  }
  lo = t - half;
  hi = t + half;
}

std::string resolve_mesh_path(const std::string& uri, const std::string& robot_file) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(robot_file).parent_path();
  const std::string pkg = "package://", file = "file://";
  if (uri.rfind(file, 0) == 0) return uri.substr(file.size());
  if (uri.rfind(pkg, 0) == 0) {
    const std::string r = uri.substr(pkg.size());
    const size_t slash = r.find('/');
    const std::string name = r.substr(0, slash), rest = slash == std::string::npos ? "" : r.substr(slash + 1);
    for (fs::path a = fs::absolute(dir.empty() ? fs::path(".") : dir);; a = a.parent_path()) {
      if (fs::exists(a / rest)) return (a / rest).string();
      if (fs::exists(a / name / rest)) return (a / name / rest).string();
      if (a == a.parent_path()) break;
    }
    return rest;  // reported as missing by the mesh loader
  }
  return fs::path(uri).is_absolute() || dir.empty() ? uri : (dir / uri).string();
}

}  // namespace freeswing
