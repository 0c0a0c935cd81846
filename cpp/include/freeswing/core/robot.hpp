#pragma once
// A serial chain of revolute joints, in one canonical form shared by every loader:
//
//   T(q) = P0 · Rz(q1) · P1 · Rz(q2) · P2 · … · Rz(qn) · Pn
//
// P0 is the base frame, Pi the fixed transform after joint i (Pn includes the tool). Joint i
// rotates about the z axis of the frame just before Rz(qi) ("joint frame" i−1). Standard DH is
// Pi = Rz(offset)·Tz(d)·Tx(a)·Rx(α); modified DH and URDF are brought to the same form by the
// loaders. Link i's inertial data are stored in its body frame Bi = (frame after Rz(qi))·Ei.
// The KDL chain (segments with RotZ joints, tips Pi) is built from this form.
#include <Eigen/Dense>
#include <kdl/chain.hpp>
#include <map>
#include <string>
#include <vector>

namespace freeswing {

constexpr int kMaxJoints = 12;  // fixed-size kernels are sized for this

// The one tolerance of every joint-limit check (rad). Code that produces joint angles (sweeps,
// IK, samples) keeps them inside [lower, upper] exactly; code that checks an angle allows this
// much beyond, so rounding (degrees to radians, sums of steps) is never a violation while any
// real excursion (a nano-radian is far below any joint's resolution) is.
constexpr double kLimitTolerance = 1e-9;

struct Joint {
  std::string name;      // "J1".."Jn"
  std::string label;     // the source file's own name for the joint (URDF), may be empty
  double lower = -M_PI;  // rad
  double upper = M_PI;   // rad
  bool continuous = false;        // no mechanical stop (URDF "continuous"): limits set to ±360°
  double max_velocity = 0.0;      // rad/s, 0 = not given
  double max_acceleration = 0.0;  // rad/s^2, 0 = not given
  double max_torque = 0.0;        // N·m, 0 = not given
  double brake_torque = 0.0;      // N·m its brake can hold once engaged (YAML brake_torque_nm), 0 = not given
};

inline bool within_limits(const Joint& j, double q) {
  return q >= j.lower - kLimitTolerance && q <= j.upper + kLimitTolerance;
}
inline double clamp_to_limits(const Joint& j, double q) { return q < j.lower ? j.lower : q > j.upper ? j.upper : q; }

struct LinkInertia {
  double mass = 0.0;                                   // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       // m, in the body frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   // kg·m², about the COM, body axes
};

// A collision shape of the URDF (<collision>), kept with the chain link that carries it; for
// DH YAML robots: a capsule per link with `collision: {radius: R}` (docs/collision.md).
struct CollisionShape {
  enum class Type { Box, Cylinder, Sphere, Mesh, Capsule };
  Type type = Type::Box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: x y z; cylinder: radius length 0;
                                                   // sphere: radius 0 0; mesh: scale x y z;
                                                   // capsule: radius length 0 (along local z)
  std::string mesh;        // mesh file name as written in the URDF (mesh only)
  std::string link;        // the URDF link it belongs to (a lumped side link keeps its name)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // in the carrying link's body frame
};

// Which part of a URDF tree is the chain. Empty = default: the root link, and the only leaf a
// chain of revolute joints can end at.
struct ChainSelection {
  std::string base_link, tip_link;
  // Positions of joints off the chain (deg, or m for a prismatic joint), by URDF joint name: the
  // pose of the side subtrees and of the fixed parts (links above the base, other branches) that
  // are checked for collisions. Joints not named stay at zero.
  std::map<std::string, double> other_joints_deg;
};

class Robot {
 public:
  Robot(std::string name, Eigen::Isometry3d base, std::vector<Eigen::Isometry3d> after,
        std::vector<Eigen::Isometry3d> body, std::vector<LinkInertia> links,
        std::vector<Joint> joints);

  // Loaders: from_file picks the format by extension from the registry (robot_format.hpp:
  // YAML DH file .yaml/.yml, URDF .urdf/.xml, and any registered). `chain` selects the base and
  // tip links of a URDF tree (a format that is one chain refuses a selection).
  static Robot from_file(const std::string& path, const ChainSelection& chain = {});
  static Robot from_yaml(const std::string& path);
  static Robot from_urdf(const std::string& path, const ChainSelection& chain = {});
  static Robot from_urdf_string(const std::string& xml, const std::string& source = "<string>",
                                const ChainSelection& chain = {});

  int n() const { return static_cast<int>(joints_.size()); }
  const std::string& name() const { return name_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const std::vector<LinkInertia>& links() const { return links_; }
  const Eigen::Isometry3d& base() const { return base_; }
  const Eigen::Isometry3d& after(int i) const { return after_[i]; }  // P_{i+1}, 0-based joint i
  const Eigen::Isometry3d& body(int i) const { return body_[i]; }    // E_{i+1}
  const KDL::Chain& chain() const { return chain_; }
  // False for a kinematics-only file (no link mass or inertia at all).
  bool has_dynamics() const { return has_dynamics_; }
  Eigen::VectorXd lower() const;
  Eigen::VectorXd upper() const;

  // The file the robot came from ("" if built in code) and, for a URDF, the names of the links:
  // link_labels()[0] the base link, [i] the child link of joint i (its body frame).
  const std::string& source() const { return source_; }
  const std::vector<std::string>& link_labels() const { return link_labels_; }
  // Collision shapes per link: [0] the fixed base, [i] link i (pose in body frame i). Subtrees
  // lumped into a chain link bring their shapes with them. YAML robots: capsules (optional).
  const std::vector<std::vector<CollisionShape>>& collision() const { return collision_; }
  void set_source(std::string file, std::vector<std::string> link_labels,
                  std::vector<std::vector<CollisionShape>> collision);
  // A URDF's whole link tree as (child, parent) pairs (the root's parent is ""), for the
  // collision model's adjacency; empty for YAML robots.
  const std::vector<std::pair<std::string, std::string>>& link_tree() const { return link_tree_; }
  void set_link_tree(std::vector<std::pair<std::string, std::string>> tree) { link_tree_ = std::move(tree); }

  // Resolves a user joint reference: "J3", "3" or a joint name → 0-based index.
  int joint_index(const std::string& ref, const std::string& argname = "joint") const;
  int joint_index(int one_based, const std::string& argname = "joint") const;

  // Checks a configuration's size and finiteness; the message names `argname`.
  void check_q(const Eigen::Ref<const Eigen::VectorXd>& q, const std::string& argname = "q") const;

 private:
  void build_chain();
  void check_dynamics();

  std::string name_;
  Eigen::Isometry3d base_;
  std::vector<Eigen::Isometry3d> after_;
  std::vector<Eigen::Isometry3d> body_;
  std::vector<LinkInertia> links_;
  std::vector<Joint> joints_;
  KDL::Chain chain_;
  bool has_dynamics_ = false;
  std::string source_;
  std::vector<std::string> link_labels_;
  std::vector<std::vector<CollisionShape>> collision_;
  std::vector<std::pair<std::string, std::string>> link_tree_;
};

}  // namespace freeswing
