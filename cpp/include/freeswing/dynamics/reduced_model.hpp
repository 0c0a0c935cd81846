#pragma once
// Dynamics model reconfiguration (docs/method.md §4, paper §3.1): when joint k swings freely, every joint
// but the active one and the passive one (k) is locked, and the arm becomes a 2-DOF chain:
//   base  = links before the proximal joint (fixed to the ground),
//   proximal body = the link between the two joints,
//   distal body   = every link after the distal joint, fused at the current angles.
// Active = J(k−1) (the front joint, proximal) by default; J(k+1) when k is J1 or when the
// "back" side is asked for (then the passive joint is the proximal one). Any other healthy joint
// may be the active one (the index constructor): the bodies between the two joints are locked
// into the proximal body, those after the distal joint into the distal one, at the angles of q.
//
// The model is stated in absolute joint angles: at (qa, qp) = (q[a], q[p]) it is the full arm at q.
// Two evaluations: a closed form (allocation-free, the hot path of the simulator) and KDL's
// ChainDynParam on the 2-segment KDL chain (the reference the closed form is tested against).
#include <Eigen/Dense>
#include <kdl/chain.hpp>
#include <memory>
#include <string>
#include <vector>

#include "freeswing/core/robot.hpp"

namespace freeswing {

// A rigid body: mass, COM and inertia about the COM, both in the frame it is expressed in.
struct BodyInertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

// Fuses bodies given in a common frame (KDL::RigidBodyInertia sum: the parallel-axis theorem).
BodyInertia fuse(const std::vector<BodyInertia>& bodies);
// Re-expresses a body given in frame b in frame a, with T_ab the pose of b in a.
BodyInertia transform(const Eigen::Isometry3d& T_ab, const BodyInertia& body);

enum class AxisRelation { Perpendicular, Parallel, General };
const char* to_string(AxisRelation r);

enum class ActiveSide { Front, Back };
ActiveSide parse_active_side(const std::string& s);  // "front" | "back"
// The 0-based active joint of side for failed joint `failed` of an n-joint arm (front = J(k−1),
// J2 when J1 fails; back = J(k+1)); InputError when the side has no joint.
int side_joint(int n, int failed, ActiveSide side);

class ReducedModel {
 public:
  // failed: 0-based joint index; q: the configuration at failure; gravity in the base frame;
  // dq: the joint velocities at failure (rad/s, all n; empty = at rest). The other joints are
  // braked at once; the brake impulses act on their own coordinates only, so the two free
  // joints keep their generalized momenta (M dq)_a, (M dq)_p of the full arm, and the model
  // starts with the velocities (dqa0, dqp0) that give those momenta (see dqa0(), dqp0()).
  ReducedModel(const Robot& robot, int failed, const Eigen::VectorXd& q,
               ActiveSide side = ActiveSide::Front,
               const Eigen::Vector3d& gravity = Eigen::Vector3d::Zero(),
               const Eigen::VectorXd& dq = Eigen::VectorXd());
  // Any healthy joint `active` (0-based, != failed) as the active one.
  ReducedModel(const Robot& robot, int failed, const Eigen::VectorXd& q, int active,
               const Eigen::Vector3d& gravity = Eigen::Vector3d::Zero(),
               const Eigen::VectorXd& dq = Eigen::VectorXd());

  int active_joint() const { return active_; }    // 0-based
  int passive_joint() const { return passive_; }  // 0-based (the failed joint)
  bool active_is_proximal() const { return active_ < passive_; }
  double qa0() const { return q0_(active_); }
  double qp0() const { return q0_(passive_); }
  const Eigen::VectorXd& q0() const { return q0_; }
  // Velocities of the active and passive joints just after the others are braked (rad/s).
  double dqa0() const { return dqa0_; }
  double dqp0() const { return dqp0_; }
  const Eigen::VectorXd& dq_at_failure() const { return dq_fail_; }
  // Limits of the active joint (rad), from the robot.
  double active_lower() const { return active_lo_; }
  double active_upper() const { return active_hi_; }
  // The robot file's data of the two joints (limits: position, speed, acceleration, torque).
  const Joint& active_joint_data() const { return active_joint_; }
  const Joint& passive_joint_data() const { return passive_joint_; }
  double passive_lower() const { return passive_joint_.lower; }
  double passive_upper() const { return passive_joint_.upper; }
  const Eigen::Vector3d& gravity() const { return gravity_; }
  int n_robot() const { return static_cast<int>(q0_.size()); }

  AxisRelation axis_relation() const { return relation_; }
  double axis_angle() const { return axis_angle_; }  // rad, between the two joint axes (0..π/2)
  // 0-based link indices fused into the active and the passive link.
  const std::vector<int>& active_links() const { return active_is_proximal() ? prox_links_ : dist_links_; }
  const std::vector<int>& passive_links() const { return active_is_proximal() ? dist_links_ : prox_links_; }
  // Active/passive link inertia in the frame after its own joint's rotation at q0 (the joint
  // axis is z of that frame; origin on the axis).
  const BodyInertia& active_body() const { return active_is_proximal() ? prox_ : dist_; }
  const BodyInertia& passive_body() const { return active_is_proximal() ? dist_ : prox_; }
  // The same in the base frame at q0.
  BodyInertia active_body_world() const;
  BodyInertia passive_body_world() const;

  // Closed form, allocation-free. Order of rows/columns: (active, passive).
  Eigen::Matrix2d mass_matrix(double qa, double qp) const;
  Eigen::Vector2d bias(double qa, double qp, double dqa, double dqp) const;  // Coriolis/centrifugal
  Eigen::Vector2d gravity_torque(double qa, double qp) const;                 // zero in orbit
  // M, and h + g in one pass (the simulator's call).
  void evaluate(double qa, double qp, double dqa, double dqp, Eigen::Matrix2d& M,
                Eigen::Vector2d& hg) const;
  double kinetic_energy(double qa, double qp, double dqa, double dqp) const;

  // KDL::ChainDynParam on the 2-DOF chain (reference; allocates a solver per call).
  const KDL::Chain& kdl_chain() const { return *chain_; }
  Eigen::Matrix2d mass_matrix_kdl(double qa, double qp) const;
  Eigen::Vector2d bias_kdl(double qa, double qp, double dqa, double dqp) const;
  Eigen::Vector2d gravity_torque_kdl(double qa, double qp) const;

 private:
  void build(const Robot& robot, int failed, int active, const Eigen::VectorXd& dq);
  // Closed form in proximal/distal order: q1 proximal, q2 distal.
  void eval12(double q2, Eigen::Matrix2d& M, Eigen::Matrix2d* dM) const;
  Eigen::Vector2d gravity12(double q1, double q2) const;

  int active_ = 0, passive_ = 0, j1_ = 0, j2_ = 0;
  Eigen::VectorXd q0_, dq_fail_;
  double dqa0_ = 0, dqp0_ = 0, active_lo_ = -M_PI, active_hi_ = M_PI;
  Eigen::Vector3d gravity_;
  Joint active_joint_, passive_joint_;
  AxisRelation relation_ = AxisRelation::General;
  double axis_angle_ = 0.0;
  std::vector<int> prox_links_, dist_links_;
  Eigen::Isometry3d base_j1_;  // joint frame of the proximal joint in the base frame (z = axis)
  Eigen::Isometry3d f1_j2_;    // joint frame of the distal joint in the proximal body frame F1
  BodyInertia prox_;           // in F1 = joint frame j1 · Rz(q1)
  BodyInertia dist_;           // in F2 = joint frame j2 · Rz(q2)
  // Precomputed closed-form constants (F1 coordinates).
  Eigen::Vector3d u_, v2_;  // distal axis direction, and the linear part p12 × u of its twist
  Eigen::Matrix3d I1o_;     // proximal inertia about F1's origin
  // M11, M12, M22 are trigonometric polynomials of degree 2 in q2 (R(q2) enters at most
  // quadratically): c0 + c1 cos q2 + s1 sin q2 + c2 cos 2q2 + s2 sin 2q2, fitted exactly from
  // five samples of eval12. Row i = entry (M11, M12, M22), columns (c0, c1, s1, c2, s2).
  Eigen::Matrix<double, 3, 5> trig_;
  std::shared_ptr<KDL::Chain> chain_;
};

}  // namespace freeswing
