#pragma once
// Collision shapes as plain data (no FCL types): the robot's link geometry (Robot::collision():
// URDF <collision> elements, or a capsule per DH link) and the scenario's obstacles.
// collision_world.hpp turns them into FCL objects. Lengths in metres; a shape's pose is in the frame of what carries it
// (a robot body's moving frame, or the base frame for obstacles).
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace freeswing {

struct Shape {
  enum class Kind { Box, Sphere, Cylinder, Capsule, Mesh };
  Kind kind = Kind::Sphere;
  // Box: full side lengths. Sphere/Cylinder/Capsule: radius; Cylinder/Capsule: length along
  // the local z axis (centred on the origin; a capsule's length excludes its caps).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double radius = 0, length = 0;
  // Mesh: triangles in the shape's local frame (already scaled).
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::string source;  // the mesh file, or empty
  // A robot link mesh checked as its convex hull (convex to within 1 % of its size).
  bool convex = false;
  // A mesh read back from summary.json (pipeline/summary_reader.cpp), which holds its bounds and
  // triangle count but not its triangles: what bounds() and the writer give while it has none.
  Eigen::Vector3d bounds_lo_as_read = Eigen::Vector3d::Constant(NAN), bounds_hi_as_read = Eigen::Vector3d::Constant(NAN);
  long long triangles_as_read = -1;

  static Shape box(const Eigen::Vector3d& size, const Eigen::Isometry3d& pose);
  static Shape sphere(double radius, const Eigen::Vector3d& center);
  static Shape cylinder(double radius, double length, const Eigen::Isometry3d& pose);
  // The capsule (or sphere, for a zero-length segment) of radius r around segment a–b.
  static Shape capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius);
  // Loads a triangle mesh (STL, OBJ, DAE, … through assimp), scaled per axis; InputError
  // names `what` and the file when it cannot be read or has no triangles.
  static Shape mesh(const std::string& file, const Eigen::Vector3d& scale,
                    const Eigen::Isometry3d& pose, const std::string& what);

  const char* kind_name() const;
  // Radius of a sphere about the carrier frame's origin that contains the shape.
  double reach() const;
  // Axis-aligned bounds in the carrier frame.
  void bounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const;
};

// The file a URDF mesh refers to: "package://pkg/rest" is looked up as <ancestor>/rest or
// <ancestor>/pkg/rest for the ancestors of the robot file's folder; "file://" is a path;
// anything else is relative to the robot file.
std::string resolve_mesh_path(const std::string& uri, const std::string& robot_file);

}  // namespace freeswing
