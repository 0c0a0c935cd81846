// Robot from URDF, parsed with urdfdom; the chain is walked from the root link to the single
// leaf. Revolute/continuous joints become chain joints, fixed joints are folded into the
// neighbouring transforms and their links' inertia fused into the moving body before them.
#include <kdl/rigidbodyinertia.hpp>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "freeswing/core/error.hpp"
#include "detail/kdl_convert.hpp"
#include "freeswing/core/robot.hpp"
#include "detail/transforms.hpp"

namespace freeswing {

namespace {

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

// The link's inertia as a KDL body expressed in the frame `frame_from_link` maps from.
KDL::RigidBodyInertia link_inertia(const urdf::Link& link, const Eigen::Isometry3d& frame_from_link) {
  if (!link.inertial) return KDL::RigidBodyInertia::Zero();
  const urdf::Inertial& in = *link.inertial;
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Isometry3d link_from_inertial = to_iso(in.origin);
  // Inertia about the COM in the inertial frame's axes → express in the link frame axes.
  const Eigen::Matrix3d R = link_from_inertial.linear();
  KDL::RigidBodyInertia body(in.mass, to_kdl(Eigen::Vector3d(link_from_inertial.translation())),
                             to_kdl_rot_inertia(R * I * R.transpose()));
  return to_kdl(frame_from_link) * body;
}

LinkInertia from_kdl(const KDL::RigidBodyInertia& rb) {
  LinkInertia L;
  L.mass = rb.getMass();
  L.com = to_eigen(rb.getCOG());
  Eigen::Matrix3d Io = Eigen::Map<const Eigen::Matrix3d>(rb.getRotationalInertia().data);
  Io = 0.5 * (Io + Io.transpose());
  // KDL's rotational inertia is about the reference origin; shift to the COM.
  const Eigen::Vector3d c = L.com;
  L.inertia = Io - L.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  return L;
}

// A mesh's file: "package://pkg/rest" is looked up as <ancestor>/rest or <ancestor>/pkg/rest for
// the ancestors of the URDF's folder; "file://" is a path; anything else is relative to the URDF.
std::string mesh_path(const std::string& uri, const std::string& source) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(source).parent_path();
  const std::string pkg = "package://", file = "file://";
  if (uri.rfind(file, 0) == 0) return uri.substr(file.size());
  if (uri.rfind(pkg, 0) == 0) {
    const std::string r = uri.substr(pkg.size());
    const size_t slash = r.find('/');
    const std::string name = r.substr(0, slash), rest = slash == std::string::npos ? "" : r.substr(slash + 1);
    for (fs::path a = fs::absolute(dir.empty() ? fs::path(".") : dir); ; a = a.parent_path()) {
      if (fs::exists(a / rest)) return (a / rest).string();
      if (fs::exists(a / name / rest)) return (a / name / rest).string();
      if (a == a.parent_path()) break;
    }
    return rest;  // reported as missing by the mesh loader
  }
  return fs::path(uri).is_absolute() || dir.empty() ? uri : (dir / uri).string();
}

// The link's <collision> elements as shapes in the frame `frame_from_link` maps from.
void link_collisions(const urdf::Link& link, const Eigen::Isometry3d& frame_from_link,
                     const std::string& source, std::vector<Shape>& out) {
  for (const auto& col : link.collision_array) {
    if (!col || !col->geometry) continue;
    const Eigen::Isometry3d T = frame_from_link * to_iso(col->origin);
    const std::string what = source + ": link '" + link.name + "': <collision>";
    switch (col->geometry->type) {
      case urdf::Geometry::SPHERE: {
        const auto& g = static_cast<const urdf::Sphere&>(*col->geometry);
        Shape sh = Shape::sphere(g.radius, Eigen::Vector3d::Zero());
        sh.pose = T;
        out.push_back(sh);
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& g = static_cast<const urdf::Box&>(*col->geometry);
        out.push_back(Shape::box({g.dim.x, g.dim.y, g.dim.z}, T));
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& g = static_cast<const urdf::Cylinder&>(*col->geometry);
        out.push_back(Shape::cylinder(g.radius, g.length, T));
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& g = static_cast<const urdf::Mesh&>(*col->geometry);
        out.push_back(Shape::mesh(mesh_path(g.filename, source), {g.scale.x, g.scale.y, g.scale.z}, T, what));
        break;
      }
    }
  }
}

}  // namespace

Robot Robot::from_urdf_string(const std::string& xml, const std::string& source) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) throw InputError(source + ": not a valid URDF (urdfdom could not parse it)");
  urdf::LinkConstSharedPtr link = model->getRoot();
  if (!link) throw InputError(source + ": URDF has no root link");

  Eigen::Isometry3d P0 = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> after, body;
  std::vector<LinkInertia> links;
  std::vector<Joint> joints;
  // `pending`: current link frame relative to the frame just after the last joint's Rz (or to
  // the base before the first joint). `inertia`: the moving body being accumulated.
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
  KDL::RigidBodyInertia inertia = KDL::RigidBodyInertia::Zero();
  RobotGeometry geom;  // body 0: links before the first joint; body i: links joint i moves
  geom.bodies.emplace_back();
  geom.names.push_back(link->name);
  geom.aliases.emplace_back();
  auto close_body = [&]() {
    if (joints.empty()) return;
    Eigen::Isometry3d body_from_after = body.back().inverse();
    links.back() = from_kdl(to_kdl(body_from_after) * inertia);
  };
  while (true) {
    if (!joints.empty()) inertia = inertia + link_inertia(*link, pending);
    link_collisions(*link, pending, source, geom.bodies.back());
    if (link->name != geom.names.back()) geom.aliases.back().push_back(link->name);
    if (link->child_joints.empty()) break;
    if (link->child_joints.size() > 1)
      throw InputError(source + ": link '" + link->name +
                       "' has several child joints; freeswing needs a serial chain");
    const urdf::Joint& j = *link->child_joints[0];
    const Eigen::Isometry3d origin = to_iso(j.parent_to_joint_origin_transform);
    if (j.type == urdf::Joint::FIXED) {
      pending = pending * origin;
    } else if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
      Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
      if (!(axis.norm() > 1e-12))
        throw InputError(source + ": joint '" + j.name + "': field 'axis' is zero");
      axis.normalize();
      Eigen::Isometry3d Ra = Eigen::Isometry3d::Identity();
      Ra.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis)
                        .toRotationMatrix();
      const Eigen::Isometry3d before = pending * origin * Ra;  // z of this frame = joint axis
      if (joints.empty()) {
        P0 = before;
      } else {
        close_body();
        after.back() = before;
      }
      Joint J;
      J.name = "J" + std::to_string(joints.size() + 1);
      J.label = j.name;
      if (j.type == urdf::Joint::REVOLUTE) {
        if (!j.limits)
          throw InputError(source + ": joint '" + j.name + "': field 'limit' is missing");
        J.lower = j.limits->lower;
        J.upper = j.limits->upper;
        if (!(J.lower < J.upper))
          throw InputError(source + ": joint '" + j.name +
                           "': field 'limit': lower must be below upper");
        J.max_velocity = std::max(0.0, j.limits->velocity);
        J.max_torque = std::max(0.0, j.limits->effort);
      }
      joints.push_back(J);
      body.push_back(Ra.inverse());  // child link frame relative to the frame after Rz
      after.push_back(Eigen::Isometry3d::Identity());
      links.emplace_back();
      pending = Ra.inverse();
      inertia = KDL::RigidBodyInertia::Zero();
      geom.bodies.emplace_back();
      geom.names.push_back(j.child_link_name);
      geom.aliases.emplace_back();
    } else {
      throw InputError(source + ": joint '" + j.name +
                       "': only revolute, continuous and fixed joints are supported");
    }
    link = model->getLink(j.child_link_name);
    if (!link) throw InputError(source + ": joint '" + j.name + "' has no child link");
  }
  if (joints.empty()) throw InputError(source + ": URDF has no revolute joints");
  close_body();
  after.back() = pending;  // tool frame = the leaf link's frame
  Robot robot(model->getName(), P0, after, body, links, joints);
  robot.set_geometry(std::move(geom));
  return robot;
}

Robot Robot::from_urdf(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open robot file");
  std::stringstream ss;
  ss << f.rdbuf();
  return from_urdf_string(ss.str(), path);
}

}  // namespace freeswing
