// Robot from URDF, parsed with urdfdom. The chain is the path of the tree from the base link to
// the tip link (default: the root, and the only leaf a revolute chain can end at). Revolute and
// continuous joints on it are the chain joints; fixed joints on it are folded into the
// neighbouring transforms. Everything else the chain carries — side subtrees such as fingers,
// cameras, flanges, whatever their joints (held at zero, the URDF's reference pose) — is lumped
// rigidly, mass, inertia and collision shapes, into the chain link that carries it, so the mass
// matrix is that of the whole tree with every non-chain joint locked.
#include <console_bridge/console.h>
#include <kdl/rigidbodyinertia.hpp>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <mutex>
#include <set>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "core/input_file.hpp"
#include "core/kdl_convert.hpp"
#include "freeswing/core/robot.hpp"
#include "freeswing/core/robot_format.hpp"
#include "core/transforms.hpp"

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

// The link's <collision> shapes, posed in the frame `frame_from_link` maps from.
void add_collision(const urdf::Link& link, const Eigen::Isometry3d& frame_from_link,
                   std::vector<CollisionShape>& out) {
  std::vector<urdf::CollisionSharedPtr> all = link.collision_array;
  if (all.empty() && link.collision) all.push_back(link.collision);
  for (const auto& c : all) {
    if (!c || !c->geometry) continue;
    CollisionShape s;
    s.link = link.name;
    s.pose = frame_from_link * to_iso(c->origin);
    switch (c->geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*c->geometry);
        s.type = CollisionShape::Type::Box;
        s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& y = static_cast<const urdf::Cylinder&>(*c->geometry);
        s.type = CollisionShape::Type::Cylinder;
        s.size = Eigen::Vector3d(y.radius, y.length, 0);
        break;
      }
      case urdf::Geometry::SPHERE: {
        s.type = CollisionShape::Type::Sphere;
        s.size = Eigen::Vector3d(static_cast<const urdf::Sphere&>(*c->geometry).radius, 0, 0);
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(*c->geometry);
        s.type = CollisionShape::Type::Mesh;
        s.mesh = m.filename;
        s.size = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
        break;
      }
      default:
        continue;
    }
    out.push_back(s);
  }
}

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

bool moves(const urdf::Joint& j) { return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS; }

// Why the joint cannot be a chain joint ("" if it can).
std::string chain_refusal(const urdf::Joint& j) {
  const std::string who = "URDF joint '" + j.name + "'";
  if (j.type == urdf::Joint::FIXED) return "";
  if (!moves(j))
    return who + " is " + type_name(j.type) +
           " and lies on the chain from base to tip; freeswing models chains of revolute joints "
           "(choose another tip_link, or make the joint fixed)";
  if (j.mimic)
    return who + " is a mimic joint (it follows '" + j.mimic->joint_name +
           "') and lies on the chain from base to tip; every chain joint must move on its own";
  return "";
}

// Links from `base` (first) to `tip` (last), or empty if tip is not in base's subtree.
std::vector<urdf::LinkConstSharedPtr> path_between(const urdf::LinkConstSharedPtr& base,
                                                   urdf::LinkConstSharedPtr tip) {
  std::vector<urdf::LinkConstSharedPtr> path;
  for (; tip; tip = tip->getParent()) {
    path.push_back(tip);
    if (tip == base) {
      std::reverse(path.begin(), path.end());
      return path;
    }
  }
  return {};
}

// A number for a message: 6 significant digits (std::to_string printed 1e308 with 309 digits).
std::string short_num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

std::string names(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "'" : ", '") + x + "'";
  return s;
}

// Size, element nesting depth and link count, bounded before urdfdom sees the text: its XML
// parser recurses per nesting level (deep documents overflow the stack) and takes time quadratic
// in the depth, and the model it builds frees a chain of links recursively (a chain of 140 000
// links overflowed the stack there).
void check_xml_bounds(const std::string& xml, const std::string& source) {
  if (static_cast<double>(xml.size()) > caps::kUrdfBytes)
    throw InputError(source + ": URDF of " + std::to_string(xml.size()) + " bytes, above the cap of " +
                     std::to_string(static_cast<long long>(caps::kUrdfBytes)) + " bytes");
  int depth = 0;
  double links = 0;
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
    // <link> elements of the <robot> (depth 1 before this tag opens): the model's links.
    if (depth == 1 && xml.compare(i + 1, 4, "link") == 0 && i + 5 < n &&
        (std::isspace(static_cast<unsigned char>(xml[i + 5])) || xml[i + 5] == '/' || xml[i + 5] == '>'))
      ++links;
    if (xml[j - 1] != '/' && ++depth > caps::kUrdfDepth)
      throw InputError(source + ": URDF elements nested more than " + std::to_string(caps::kUrdfDepth) +
                       " deep (above the cap)");
    i = j;
  }
  if (links > caps::kUrdfLinks)
    throw InputError(source + ": URDF of " + std::to_string(static_cast<long long>(links)) +
                     " links, above the cap of " + std::to_string(static_cast<long long>(caps::kUrdfLinks)));
}

// Frees urdfdom's model without recursion: a link owns its children (shared_ptr), so the last
// reference to a chain's root freed the whole chain one stack frame per link. Dropping every
// link's child pointers first (the model's map still owns each link) frees them one by one.
void flatten(const urdf::ModelInterfaceSharedPtr& model) {
  if (!model) return;
  for (auto& kv : model->links_)
    if (kv.second) kv.second->child_links.clear();
}
struct FlatFree {
  urdf::ModelInterfaceSharedPtr model;
  ~FlatFree() { flatten(model); }
};

// urdfdom says why it refuses a file only through console_bridge (printed on stderr): the
// messages are collected instead and become the InputError's reason (the element at fault).
class UrdfLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && lines.size() < 3) lines.push_back(text);
  }
  std::vector<std::string> lines;
};

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source) {
  static std::mutex mu;  // console_bridge's output handler is process-wide
  std::lock_guard<std::mutex> lock(mu);
  UrdfLog log;
  struct Restore {
    ~Restore() { console_bridge::restorePreviousOutputHandler(); }
  };
  console_bridge::useOutputHandler(&log);
  Restore restore;
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw InputError(source + ": not a valid URDF (" + e.what() + ")");
  }
  if (!model) {
    // TinyXML's descriptions of a syntax error (it gives urdfdom no line): the file is not XML.
    static const std::set<std::string> xml_syntax{
        "Error", "Failed to open file", "Error parsing Element.", "Failed to read Element name",
        "Error reading Element value.", "Error reading Attributes.", "Error: empty tag.",
        "Error reading end tag.", "Error parsing Unknown.", "Error parsing Comment.",
        "Error parsing Declaration.", "Error document empty.",
        "Error null (0) or unexpected EOF found in input stream.", "Error parsing CDATA."};
    if (log.lines.size() == 1 && xml_syntax.count(log.lines[0]))
      throw InputError(source + ": not well-formed XML (" + log.lines[0] + ")");
    std::string why;
    for (const auto& l : log.lines) why += (why.empty() ? "" : "; ") + l;
    throw InputError(source + ": not a valid URDF (" + (why.empty() ? "urdfdom could not parse it" : why) + ")");
  }
  // The tree walks below recurse once per link: bound the links before walking.
  if (static_cast<double>(model->links_.size()) > caps::kUrdfLinks) {
    flatten(model);
    throw InputError(source + ": URDF of " + std::to_string(model->links_.size()) + " links, above the cap of " +
                     std::to_string(static_cast<long long>(caps::kUrdfLinks)));
  }
  return model;
}

}  // namespace

Robot Robot::from_urdf_string(const std::string& xml, const std::string& source,
                              const ChainSelection& sel) {
  check_xml_bounds(xml, source);
  const urdf::ModelInterfaceSharedPtr model = parse_urdf(xml, source);
  const FlatFree free_flat{model};  // destroyed before `model`
  if (!model->getRoot()) throw InputError(source + ": URDF has no root link");

  std::vector<std::string> all_links;
  for (const auto& kv : model->links_) all_links.push_back(kv.first);
  std::sort(all_links.begin(), all_links.end());
  auto find_link = [&](const std::string& name, const char* field) {
    urdf::LinkConstSharedPtr l = model->getLink(name);
    if (!l)
      throw InputError(source + ": " + field + " '" + name + "': no such link (links: " +
                       names(all_links) + ")");
    return l;
  };
  const urdf::LinkConstSharedPtr base =
      sel.base_link.empty() ? model->getRoot() : find_link(sel.base_link, "base_link");

  std::vector<urdf::LinkConstSharedPtr> path;
  if (!sel.tip_link.empty()) {
    path = path_between(base, find_link(sel.tip_link, "tip_link"));
    if (path.empty())
      throw InputError(source + ": tip_link '" + sel.tip_link + "' is not below base_link '" +
                       base->name + "' in the URDF tree");
  } else {
    // Candidate tips: leaves reached from the base through revolute, continuous and fixed
    // (non-mimic) joints, with at least one revolute joint on the way.
    std::vector<std::pair<std::string, int>> cand;  // leaf, revolute joints on its path
    std::vector<std::pair<std::string, std::string>> refused;  // leaf, why it cannot end a chain
    std::function<void(const urdf::LinkConstSharedPtr&, int, const std::string&)> walk =
        [&](const urdf::LinkConstSharedPtr& l, int nrev, const std::string& why) {
          if (l->child_joints.empty()) {
            if (why.empty() && nrev > 0) cand.emplace_back(l->name, nrev);
            else if (l != base) refused.emplace_back(l->name, why.empty() ? "no revolute joint on the way" : why);
            return;
          }
          for (const auto& j : l->child_joints) {
            const urdf::LinkConstSharedPtr c = model->getLink(j->child_link_name);
            if (c) walk(c, nrev + (moves(*j) ? 1 : 0), why.empty() ? chain_refusal(*j) : why);
          }
        };
    walk(base, 0, "");
    if (cand.size() != 1) {
      std::string list;
      for (const auto& c : cand)
        list += (list.empty() ? "'" : ", '") + c.first + "' (" + std::to_string(c.second) + " joints)";
      if (cand.empty()) {
        std::string why;
        for (const auto& r : refused) why += (why.empty() ? "" : "; ") + ("'" + r.first + "': " + r.second);
        throw InputError(source + ": no leaf link below '" + base->name +
                         "' ends a chain of revolute joints" + (why.empty() ? "" : " (" + why + ")"));
      }
      throw InputError(source + ": the URDF tree has several tips below base link '" + base->name +
                       "': " + list + "; choose one with tip_link (--tip-link)");
    }
    path = path_between(base, model->getLink(cand[0].first));
  }

  // Walk the chain. `pending`: the current path link's frame relative to the frame just after
  // the last chain joint's Rz (or to the base frame before the first). `inertia`: the moving
  // body being accumulated, in that same frame.
  Eigen::Isometry3d P0 = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> after, body;
  std::vector<LinkInertia> links;
  std::vector<Joint> joints;
  std::vector<std::string> labels{base->name};
  std::vector<std::vector<CollisionShape>> shapes(1);  // in the frame after Rz; [0] base frame
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
  KDL::RigidBodyInertia inertia = KDL::RigidBodyInertia::Zero();
  auto close_body = [&]() {
    if (joints.empty()) return;
    links.back() = from_kdl(to_kdl(body.back().inverse()) * inertia);
  };
  // Off-chain joints at the positions chain.other_joints_deg gives (zero otherwise): the parent
  // link's frame to the child's.
  std::set<std::string> on_path;
  for (size_t p = 1; p < path.size(); ++p) on_path.insert(path[p]->parent_joint->name);
  for (const auto& [name, v] : sel.other_joints_deg) {
    const urdf::JointConstSharedPtr j = model->getJoint(name);
    if (!j) throw InputError(source + ": robot.other_joints_deg: no joint '" + name + "' in the URDF");
    if (on_path.count(name))
      throw InputError(source + ": robot.other_joints_deg: '" + name + "' is a joint of the chain (give its angle in q)");
    if (!std::isfinite(v)) throw InputError(source + ": robot.other_joints_deg: '" + name + "' is not finite");
  }
  auto joint_transform = [&](const urdf::Joint& j) {
    Eigen::Isometry3d T = to_iso(j.parent_to_joint_origin_transform);
    const auto it = sel.other_joints_deg.find(j.name);
    if (it == sel.other_joints_deg.end() || j.type == urdf::Joint::FIXED) return T;
    Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!(axis.norm() > 1e-12)) return T;
    axis.normalize();
    Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
    if (j.type == urdf::Joint::PRISMATIC) M.translation() = it->second * axis;
    else if (moves(j)) M.linear() = Eigen::AngleAxisd(it->second * M_PI / 180, axis).toRotationMatrix();
    return T * M;
  };
  // A path link and every side subtree hanging off it (not the next path link), all rigid at
  // the off-chain joints' positions, go to the current body (to the base before J1).
  std::function<void(const urdf::Link&, const Eigen::Isometry3d&, const urdf::Link*)> lump =
      [&](const urdf::Link& l, const Eigen::Isometry3d& X, const urdf::Link* next) {
        if (!joints.empty()) inertia = inertia + link_inertia(l, X);
        add_collision(l, X, shapes.back());
        for (const auto& j : l.child_joints) {
          const urdf::LinkConstSharedPtr c = model->getLink(j->child_link_name);
          if (!c || c.get() == next) continue;
          lump(*c, X * joint_transform(*j), nullptr);
        }
      };
  for (size_t p = 0; p < path.size(); ++p) {
    const urdf::Link& link = *path[p];
    lump(link, pending, p + 1 < path.size() ? path[p + 1].get() : nullptr);
    if (p + 1 == path.size()) break;
    const urdf::Joint& j = *path[p + 1]->parent_joint;
    const std::string refusal = chain_refusal(j);
    if (!refusal.empty()) throw InputError(source + ": " + refusal);
    const Eigen::Isometry3d origin = to_iso(j.parent_to_joint_origin_transform);
    if (j.type == urdf::Joint::FIXED) {
      pending = pending * origin;
      continue;
    }
    const std::string who = source + ": URDF joint '" + j.name + "'";
    Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!(axis.norm() > 1e-12)) throw InputError(who + ": field 'axis' is zero");
    axis.normalize();
    Eigen::Isometry3d Ra = Eigen::Isometry3d::Identity();
    Ra.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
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
      if (!j.limits) throw InputError(who + ": field 'limit' is missing");
      J.lower = j.limits->lower;
      J.upper = j.limits->upper;
      if (!(J.lower < J.upper))
        throw InputError(who + ": field 'limit': lower (" + short_num(J.lower) + ") must be below upper (" +
                         short_num(J.upper) + ")");
    } else {
      // No stop: two turns of travel either way, so no motion that winds through ±180° meets
      // a false limit (the lock-angle sweep still covers one turn).
      J.continuous = true;
      J.lower = -2 * M_PI;
      J.upper = 2 * M_PI;
    }
    if (j.limits) {
      J.max_velocity = std::max(0.0, j.limits->velocity);
      J.max_torque = std::max(0.0, j.limits->effort);
    }
    joints.push_back(J);
    body.push_back(Ra.inverse());  // child link frame relative to the frame after Rz
    after.push_back(Eigen::Isometry3d::Identity());
    links.emplace_back();
    labels.push_back(path[p + 1]->name);
    shapes.emplace_back();
    pending = Ra.inverse();
    inertia = KDL::RigidBodyInertia::Zero();
  }
  if (joints.empty())
    throw InputError(source + ": no revolute joint between base link '" + base->name +
                     "' and tip link '" + path.back()->name + "'");
  close_body();
  after.back() = pending;  // tool frame = the tip link's frame

  // The robot's fixed parts: the links above the base link and every other branch hanging off
  // them (a mobile base, a torso, a head, the other arm), posed at the off-chain joints'
  // positions, are shapes of the base body (collision only: the base does not move).
  {
    std::function<void(const urdf::Link&, const Eigen::Isometry3d&, const urdf::Link*)> fixed_part =
        [&](const urdf::Link& l, const Eigen::Isometry3d& X, const urdf::Link* skip) {
          add_collision(l, X, shapes[0]);
          for (const auto& j : l.child_joints) {
            const urdf::LinkConstSharedPtr c = model->getLink(j->child_link_name);
            if (!c || c.get() == skip) continue;
            fixed_part(*c, X * joint_transform(*j), nullptr);
          }
        };
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();  // the current link's frame in the base's
    for (urdf::LinkConstSharedPtr l = base; l->getParent(); l = l->getParent()) {
      X = X * joint_transform(*l->parent_joint).inverse();
      fixed_part(*l->getParent(), X, l.get());
    }
  }
  std::vector<std::pair<std::string, std::string>> tree;
  for (const auto& name : all_links) {
    const urdf::LinkConstSharedPtr l = model->getLink(name);
    tree.emplace_back(name, l && l->getParent() ? l->getParent()->name : std::string());
  }

  // Shapes of link i: from the frame after Rz to body frame i (= the URDF link frame).
  for (size_t i = 1; i < shapes.size(); ++i)
    for (auto& s : shapes[i]) s.pose = body[i - 1].inverse() * s.pose;
  try {
    Robot r(model->getName(), P0, after, body, links, joints);
    r.set_source(source, labels, shapes);
    r.set_link_tree(std::move(tree));
    return r;
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
}

Robot Robot::from_urdf(const std::string& path, const ChainSelection& chain) {
  return from_urdf_string(detail::read_input_file(path, "robot", caps::kUrdfBytes), path, chain);
}

RobotFormat urdf_robot_format() {
  RobotFormat f;
  f.name = "urdf";
  f.description = "URDF: a tree of links; ChainSelection picks the chain";
  f.extensions = {".urdf", ".URDF", ".xml"};
  f.selects_chain = true;
  f.load = [](const std::string& path, const ChainSelection& chain) { return Robot::from_urdf(path, chain); };
  return f;
}

}  // namespace freeswing
