#include "freeswing/core/robot.hpp"

#include <kdl/frames.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/segment.hpp>

#include <cmath>
#include <sstream>

#include "freeswing/core/error.hpp"
#include "detail/kdl_convert.hpp"

namespace freeswing {

namespace {
bool finite_iso(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }
}  // namespace

Robot::Robot(std::string name, Eigen::Isometry3d base, std::vector<Eigen::Isometry3d> after,
             std::vector<Eigen::Isometry3d> body, std::vector<LinkInertia> links,
             std::vector<Joint> joints)
    : name_(std::move(name)), base_(base), after_(std::move(after)), body_(std::move(body)),
      links_(std::move(links)), joints_(std::move(joints)) {
  const size_t n = joints_.size();
  require(n >= 1, "robot '" + name_ + "': the chain has no revolute joints");
  require(n <= kMaxJoints, "robot '" + name_ + "': " + std::to_string(n) +
                               " joints; at most " + std::to_string(kMaxJoints) + " are supported");
  require(after_.size() == n && body_.size() == n && links_.size() == n,
          "robot '" + name_ + "': inconsistent joint/link counts");
  require(finite_iso(base_), "robot '" + name_ + "': base frame is not finite");
  for (size_t i = 0; i < n; ++i) {
    const std::string who = "robot '" + name_ + "', joint " + joints_[i].name;
    require(finite_iso(after_[i]) && finite_iso(body_[i]), who + ": geometry is not finite");
    const Joint& j = joints_[i];
    require(std::isfinite(j.lower) && std::isfinite(j.upper), who + ": limits must be finite");
    require(j.lower < j.upper, who + ": lower limit must be below the upper limit");
    require(j.upper - j.lower <= 2 * M_PI * 1.5 + 1e-9,
            who + ": limit range exceeds 540 deg");
    require(j.max_velocity >= 0 && j.max_acceleration >= 0 && j.max_torque >= 0,
            who + ": max_velocity/max_acceleration/max_torque must be >= 0");
    const LinkInertia& L = links_[i];
    require(std::isfinite(L.mass) && L.mass >= 0, who + ": link mass must be finite and >= 0");
    require(L.com.allFinite() && L.inertia.allFinite(), who + ": link com/inertia not finite");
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
  set_geometry({});
}

void Robot::set_geometry(RobotGeometry g) {
  const size_t B = joints_.size() + 1;
  require(g.bodies.size() <= B && g.names.size() <= B && g.aliases.size() <= B,
          "robot '" + name_ + "': collision geometry for more bodies than the chain has");
  g.bodies.resize(B);
  g.aliases.resize(B);
  for (size_t i = g.names.size(); i < B; ++i) g.names.push_back("L" + std::to_string(i));
  for (size_t i = 0; i < B; ++i)
    for (const Shape& s : g.bodies[i]) {
      const std::string who = "robot '" + name_ + "', link " + g.names[i] + ": collision " + s.kind_name();
      require(s.pose.matrix().allFinite(), who + ": pose is not finite");
      require(std::isfinite(s.radius) && s.radius >= 0 && std::isfinite(s.length) && s.length >= 0 &&
                  s.size.allFinite() && (s.size.array() >= 0).all(),
              who + ": sizes must be finite and >= 0");
    }
  for (auto& [a, b] : g.allowed) {
    require(a >= 0 && b >= 0 && a < int(B) && b < int(B), "robot '" + name_ + "': allowed collision pair out of range");
    if (a > b) std::swap(a, b);
  }
  geometry_ = std::move(g);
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
