// Robot from URDF, parsed with urdfdom; the chain is walked from the root link to the single
// leaf. Revolute/continuous joints become chain joints, fixed joints are folded into the
// neighbouring transforms and their links' inertia fused into the moving body before them.
#include <kdl/rigidbodyinertia.hpp>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "detail/input_file.hpp"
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

// Size and element nesting depth, bounded before urdfdom sees the text: its XML parser recurses
// per nesting level (deep documents overflow the stack) and takes time quadratic in the depth.
void check_xml_bounds(const std::string& xml, const std::string& source) {
  if (static_cast<double>(xml.size()) > caps::kUrdfBytes)
    throw InputError(source + ": URDF of " + std::to_string(xml.size()) + " bytes, above the cap of " +
                     std::to_string(static_cast<long long>(caps::kUrdfBytes)) + " bytes");
  int depth = 0;
  const size_t n = xml.size();
  for (size_t i = 0; i < n; ++i) {
    if (xml[i] != '<') continue;
    auto skip_to = [&](const char* end) {
      const size_t e = xml.find(end, i + 1);
      i = e == std::string::npos ? n : e + std::strlen(end) - 1;
    };
    if (xml.compare(i, 4, "<!--") == 0) { skip_to("-->"); continue; }
    if (xml.compare(i, 9, "<![CDATA[") == 0) { skip_to("]]>"); continue; }
    if (i + 1 < n && (xml[i + 1] == '?' || xml[i + 1] == '!')) { skip_to(">"); continue; }
    if (i + 1 < n && xml[i + 1] == '/') { --depth; skip_to(">"); continue; }
    // An opening tag: find its end, outside quoted attribute values.
    size_t j = i + 1;
    char quote = 0;
    for (; j < n; ++j) {
      if (quote) { if (xml[j] == quote) quote = 0; }
      else if (xml[j] == '"' || xml[j] == '\'') quote = xml[j];
      else if (xml[j] == '>') break;
    }
    if (j >= n) break;  // unterminated: urdfdom reports it
    if (xml[j - 1] != '/' && ++depth > caps::kUrdfDepth)
      throw InputError(source + ": URDF elements nested more than " + std::to_string(caps::kUrdfDepth) +
                       " deep (above the cap)");
    i = j;
  }
}

}  // namespace

Robot Robot::from_urdf_string(const std::string& xml, const std::string& source) {
  check_xml_bounds(xml, source);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw InputError(source + ": not a valid URDF (" + e.what() + ")");
  }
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
  auto close_body = [&]() {
    if (joints.empty()) return;
    Eigen::Isometry3d body_from_after = body.back().inverse();
    links.back() = from_kdl(to_kdl(body_from_after) * inertia);
  };
  while (true) {
    if (!joints.empty()) inertia = inertia + link_inertia(*link, pending);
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
  try {
    return Robot(model->getName(), P0, after, body, links, joints);
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
}

Robot Robot::from_urdf(const std::string& path) {
  return from_urdf_string(detail::read_input_file(path, "robot", caps::kUrdfBytes), path);
}

}  // namespace freeswing
