#include "freeswing/core/robot.hpp"

#include <kdl/frames.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/segment.hpp>

#include <cmath>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "core/kdl_convert.hpp"
#include "freeswing/core/kinematics.hpp"

namespace freeswing {

namespace {
bool finite_iso(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }
bool short_iso(const Eigen::Isometry3d& T) { return T.translation().cwiseAbs().maxCoeff() <= caps::kLength; }
}  // namespace

Robot::Robot(std::string name, Eigen::Isometry3d base, std::vector<Eigen::Isometry3d> after,
             std::vector<Eigen::Isometry3d> body, std::vector<LinkInertia> links,
             std::vector<Joint> joints)
    : name_(std::move(name)), base_(base), after_(std::move(after)), body_(std::move(body)),
      links_(std::move(links)), joints_(std::move(joints)) {
  // Names reach JSON and Python strings: bytes that are not UTF-8 are shown escaped.
  name_ = escape_invalid_utf8(name_);
  for (Joint& j : joints_) j.label = escape_invalid_utf8(j.label);
  const size_t n = joints_.size();
  require(n >= 1, "robot '" + name_ + "': the chain has no revolute joints");
  require(n <= kMaxJoints, "robot '" + name_ + "': " + std::to_string(n) +
                               " joints; at most " + std::to_string(kMaxJoints) + " are supported");
  require(after_.size() == n && body_.size() == n && links_.size() == n,
          "robot '" + name_ + "': inconsistent joint/link counts");
  require(finite_iso(base_), "robot '" + name_ + "': base frame is not finite");
  require(short_iso(base_), "robot '" + name_ + "': base frame: offset above the cap of 1e4 m");
  for (size_t i = 0; i < n; ++i) {
    const std::string who = "robot '" + name_ + "', joint " + joints_[i].name +
                            (joints_[i].label.empty() ? "" : " ('" + joints_[i].label + "')");
    require(finite_iso(after_[i]) && finite_iso(body_[i]), who + ": geometry is not finite");
    require(short_iso(after_[i]) && short_iso(body_[i]), who + ": an offset is above the cap of 1e4 m");
    const Joint& j = joints_[i];
    require(std::isfinite(j.lower) && std::isfinite(j.upper), who + ": limits must be finite");
    require(j.lower < j.upper, who + ": lower limit must be below the upper limit");
    // Two turns (±360°, the "unlimited" joints of many URDFs) at most: beyond that a joint
    // angle no longer names one winding the IK and the trajectories can keep apart.
    require(j.upper - j.lower <= 4 * M_PI + 1e-9,
            who + ": limit range exceeds 720 deg (two turns)");
    require(j.max_velocity >= 0 && j.max_acceleration >= 0 && j.max_torque >= 0,
            who + ": max_velocity/max_acceleration/max_torque must be >= 0");
    const LinkInertia& L = links_[i];
    require(std::isfinite(L.mass) && L.mass >= 0, who + ": link mass must be finite and >= 0");
    require(L.com.allFinite() && L.inertia.allFinite(), who + ": link com/inertia not finite");
    require(L.mass <= caps::kMass && L.inertia.cwiseAbs().maxCoeff() <= caps::kMass,
            who + ": link mass or inertia above the cap of 1e9 (kg, kg m^2)");
    require(L.com.cwiseAbs().maxCoeff() <= caps::kLength, who + ": link com above the cap of 1e4 m");
    require((L.inertia - L.inertia.transpose()).cwiseAbs().maxCoeff() <=
                1e-9 * (1.0 + L.inertia.cwiseAbs().maxCoeff()),
            who + ": link inertia must be symmetric");
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(L.inertia);
    const Eigen::Vector3d ev = es.eigenvalues();
    const double tol = 1e-9 * (1.0 + ev.cwiseAbs().maxCoeff());
    require(ev.minCoeff() >= -tol, who + ": link inertia must be positive semi-definite");
    require(ev(0) + ev(1) >= ev(2) - tol,
            who + ": link inertia violates the triangle inequality (not a physical body)");
  }
  build_chain();
  collision_.resize(n + 1);
  check_dynamics();
}

// A robot that carries mass data must have a finite, positive-definite joint-space inertia (the
// dynamics divide by it); checked at the middle of the limits. A kinematics-only file (no mass
// or inertia anywhere) is accepted: mass_matrix() and the dynamics refuse it.
void Robot::check_dynamics() {
  has_dynamics_ = false;
  for (const LinkInertia& L : links_)
    if (L.mass > 0 || L.inertia.cwiseAbs().maxCoeff() > 0) has_dynamics_ = true;
  const Eigen::VectorXd q = 0.5 * (lower() + upper());
  const Eigen::Matrix4d T = fk_kdl(*this, q).matrix();
  require(T.allFinite(), "robot '" + name_ + "': forward kinematics is not finite (lengths too large)");
  if (!has_dynamics_) return;
  const Eigen::MatrixXd M = freeswing::mass_matrix(*this, q);
  require(M.allFinite(), "robot '" + name_ + "': the mass matrix is not finite (masses, inertias or "
                         "lengths too large)");
  // Positive definite, relative to its scale: every joint must move something with inertia.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (M + M.transpose()));
  const double top = es.eigenvalues().cwiseAbs().maxCoeff();
  if (!(es.eigenvalues().minCoeff() > 1e-12 * top && top > 0)) {
    for (int i = n() - 1; i >= 0; --i)
      require(M(i, i) > 1e-12 * top,
              "robot '" + name_ + "', joint " + joints_[i].name +
                  ": the links it moves have no mass or inertia about its axis (the mass matrix "
                  "is singular)");
    throw InputError("robot '" + name_ + "': the mass matrix is not positive definite (link inertias)");
  }
}

void Robot::set_source(std::string file, std::vector<std::string> link_labels,
                       std::vector<std::vector<CollisionShape>> collision) {
  require(link_labels.empty() || link_labels.size() == joints_.size() + 1,
          "robot '" + name_ + "': link_labels: expected n + 1 names");
  require(collision.empty() || collision.size() == joints_.size() + 1,
          "robot '" + name_ + "': collision: expected n + 1 lists");
  source_ = std::move(file);
  link_labels_ = std::move(link_labels);
  for (std::string& l : link_labels_) l = escape_invalid_utf8(l);
  collision_ = std::move(collision);
  if (collision_.empty()) collision_.resize(joints_.size() + 1);
}

void Robot::build_chain() {
  chain_ = KDL::Chain();
  if (!(base_.matrix() == Eigen::Matrix4d::Identity())) {
    chain_.addSegment(KDL::Segment("base", KDL::Joint("base_fixed", KDL::Joint::Fixed),
                                   to_kdl(base_)));
  }
  for (int i = 0; i < n(); ++i) {
    const LinkInertia& L = links_[i];
    KDL::RigidBodyInertia I_body(L.mass, to_kdl(L.com), to_kdl_rot_inertia(L.inertia));
    // KDL wants the inertia in the segment tip frame: tip = (after Rz)·P_i, body = (after Rz)·E_i.
    const Eigen::Isometry3d tip_from_body = after_[i].inverse() * body_[i];
    chain_.addSegment(KDL::Segment("L" + std::to_string(i + 1),
                                   KDL::Joint(joints_[i].name, KDL::Joint::RotZ),
                                   to_kdl(after_[i]), to_kdl(tip_from_body) * I_body));
  }
}

Eigen::VectorXd Robot::lower() const {
  Eigen::VectorXd v(n());
  for (int i = 0; i < n(); ++i) v(i) = joints_[i].lower;
  return v;
}

Eigen::VectorXd Robot::upper() const {
  Eigen::VectorXd v(n());
  for (int i = 0; i < n(); ++i) v(i) = joints_[i].upper;
  return v;
}

int Robot::joint_index(int one_based, const std::string& argname) const {
  require(one_based >= 1 && one_based <= n(),
          argname + ": joint number " + std::to_string(one_based) + " is out of range 1.." +
              std::to_string(n()) + " (J1..J" + std::to_string(n()) + ")");
  return one_based - 1;
}

int Robot::joint_index(const std::string& ref, const std::string& argname) const {
  for (int i = 0; i < n(); ++i)
    if (ref == joints_[i].name || (!joints_[i].label.empty() && ref == joints_[i].label)) return i;
  std::string s = ref;
  if (!s.empty() && (s[0] == 'J' || s[0] == 'j')) s = s.substr(1);
  if (!s.empty() && s.find_first_not_of("0123456789") == std::string::npos && s.size() < 4)
    return joint_index(std::stoi(s), argname);
  throw InputError(argname + ": unknown joint '" + ref + "' (use J1..J" + std::to_string(n()) +
                   " or a joint number)");
}

void Robot::check_q(const Eigen::Ref<const Eigen::VectorXd>& q, const std::string& argname) const {
  require(q.size() == n(), argname + ": expected " + std::to_string(n()) + " joint angles, got " +
                               std::to_string(q.size()));
  require(q.allFinite(), argname + ": contains NaN or Inf");
}

}  // namespace freeswing
