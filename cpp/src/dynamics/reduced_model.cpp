#include "freeswing/dynamics/reduced_model.hpp"

#include <kdl/chaindynparam.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/segment.hpp>

#include <cmath>

#include "freeswing/core/error.hpp"
#include "core/kdl_convert.hpp"
#include "freeswing/core/kinematics.hpp"
#include "core/transforms.hpp"

namespace freeswing {

namespace {

KDL::RigidBodyInertia to_kdl(const BodyInertia& b) {
  return KDL::RigidBodyInertia(b.mass, freeswing::to_kdl(b.com), to_kdl_rot_inertia(b.inertia));
}

BodyInertia from_kdl(const KDL::RigidBodyInertia& I) {
  BodyInertia b;
  b.mass = I.getMass();
  b.com = to_eigen(I.getCOG());
  // KDL keeps the rotational inertia about the frame origin; move it to the COM.
  // getRotationalInertia() returns by value: copy it before the temporary goes away.
  const KDL::RotationalInertia Ir = I.getRotationalInertia();
  const Eigen::Matrix3d Io = Eigen::Map<const Eigen::Matrix3d>(Ir.data);
  const Eigen::Vector3d& c = b.com;
  b.inertia = Io - b.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  b.inertia = 0.5 * (b.inertia + b.inertia.transpose()).eval();
  return b;
}

Eigen::Isometry3d iso(const Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = F.R;
  T.translation() = F.p;
  return T;
}

// Inertia about the frame origin of a body (m, c, Ic about c).
inline Eigen::Matrix3d about_origin(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
  return Ic + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

KDL::JntArray jnt2(double a, double b) {
  KDL::JntArray j(2);
  j(0) = a;
  j(1) = b;
  return j;
}

}  // namespace

BodyInertia fuse(const std::vector<BodyInertia>& bodies) {
  KDL::RigidBodyInertia sum = KDL::RigidBodyInertia::Zero();
  for (const auto& b : bodies) sum = sum + to_kdl(b);
  return from_kdl(sum);
}

BodyInertia transform(const Eigen::Isometry3d& T_ab, const BodyInertia& body) {
  return from_kdl(freeswing::to_kdl(T_ab) * to_kdl(body));
}

const char* to_string(AxisRelation r) {
  switch (r) {
    case AxisRelation::Perpendicular: return "perpendicular";
    case AxisRelation::Parallel: return "parallel";
    default: return "general";
  }
}

ActiveSide parse_active_side(const std::string& s) {
  if (s == "front") return ActiveSide::Front;
  if (s == "back") return ActiveSide::Back;
  throw InputError("active: expected 'front' (the joint before the failed one) or 'back' (the "
                   "joint after it), got '" + s + "'");
}

int side_joint(int n, int failed, ActiveSide side) {
  require(failed >= 0 && failed < n, "failed_joint: out of range J1..J" + std::to_string(n));
  if (side == ActiveSide::Front && failed >= 1) return failed - 1;
  require(failed + 1 < n, "active: J" + std::to_string(failed + 1) +
                              " is the last joint; it has no next joint to act as the active one");
  return failed + 1;
}

ReducedModel::ReducedModel(const Robot& robot, int failed, const Eigen::VectorXd& q,
                           ActiveSide side, const Eigen::Vector3d& gravity,
                           const Eigen::VectorXd& dq)
    : q0_(q), gravity_(gravity) {
  require(robot.n() >= 2, "robot: the reduced model needs at least two joints");
  build(robot, failed, side_joint(robot.n(), failed, side), dq);
}

ReducedModel::ReducedModel(const Robot& robot, int failed, const Eigen::VectorXd& q, int active,
                           const Eigen::Vector3d& gravity, const Eigen::VectorXd& dq)
    : q0_(q), gravity_(gravity) {
  build(robot, failed, active, dq);
}

void ReducedModel::build(const Robot& robot, int failed, int active, const Eigen::VectorXd& dq) {
  const Eigen::VectorXd& q = q0_;
  const Eigen::Vector3d& gravity = gravity_;
  const int n = robot.n();
  require(n >= 2, "robot: the reduced model needs at least two joints");
  require(failed >= 0 && failed < n, "failed_joint: out of range J1..J" + std::to_string(n));
  require(active >= 0 && active < n, "active: J" + std::to_string(active + 1) + " is out of range J1..J" +
                                         std::to_string(n));
  require(active != failed, "active: J" + std::to_string(active + 1) +
                                " is the failed joint; the active joint must be a healthy one");
  robot.check_q(q, "q");
  require(gravity.allFinite(), "gravity: must be finite");
  active_ = active;
  passive_ = failed;
  j1_ = std::min(active, failed);
  j2_ = std::max(active, failed);

  Frame F[kMaxJoints + 1];
  joint_frames(robot, q.data(), F);
  base_j1_ = iso(F[j1_]);
  const Eigen::Isometry3d F1 = base_j1_ * rot_z(q(j1_));
  // The joints between j1 and j2 are locked at q: the distal joint's frame is fixed in F1.
  f1_j2_ = F1.inverse() * iso(F[j2_]);
  const Eigen::Isometry3d F2 = iso(F[j2_]) * rot_z(q(j2_));

  auto link_body = [&](int i) {
    BodyInertia b;
    b.mass = robot.links()[i].mass;
    b.com = robot.links()[i].com;
    b.inertia = robot.links()[i].inertia;
    return b;
  };
  auto fused = [&](int from, int to, const Eigen::Isometry3d& frame, std::vector<int>& links) {
    std::vector<BodyInertia> parts;
    for (int i = from; i < to; ++i) {
      links.push_back(i);
      const Eigen::Isometry3d W = iso(F[i]) * rot_z(q(i)) * robot.body(i);
      parts.push_back(transform(frame.inverse() * W, link_body(i)));
    }
    return fuse(parts);
  };
  prox_ = fused(j1_, j2_, F1, prox_links_);
  dist_ = fused(j2_, n, F2, dist_links_);

  const Eigen::Vector3d z1 = F[j1_].R.col(2), z2 = F[j2_].R.col(2);
  const double c = std::min(1.0, std::abs(z1.dot(z2)));
  axis_angle_ = std::acos(c);
  const double tol = 1e-6;
  relation_ = c < tol ? AxisRelation::Perpendicular
                      : (axis_angle_ < tol ? AxisRelation::Parallel : AxisRelation::General);

  // Closed-form constants in F1.
  u_ = f1_j2_.linear().col(2);
  v2_ = f1_j2_.translation().cross(u_);
  I1o_ = about_origin(prox_.mass, prox_.com, prox_.inertia);
  // Exact discrete Fourier fit on five equally spaced angles (degree 2 needs five).
  trig_.setZero();
  for (int s = 0; s < 5; ++s) {
    const double t = 2 * M_PI * s / 5;
    Eigen::Matrix2d Ms;
    eval12(t, Ms, nullptr);
    const double e[3] = {Ms(0, 0), Ms(0, 1), Ms(1, 1)};
    const double b[5] = {1.0 / 5, 2.0 / 5 * std::cos(t), 2.0 / 5 * std::sin(t),
                         2.0 / 5 * std::cos(2 * t), 2.0 / 5 * std::sin(2 * t)};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 5; ++j) trig_(i, j) += e[i] * b[j];
  }

  // The 2-DOF KDL chain: fixed base → proximal joint, proximal body, distal joint and body.
  chain_ = std::make_shared<KDL::Chain>();
  chain_->addSegment(KDL::Segment("base", KDL::Joint("base_fixed", KDL::Joint::Fixed),
                                  freeswing::to_kdl(base_j1_)));
  chain_->addSegment(KDL::Segment("proximal", KDL::Joint("J" + std::to_string(j1_ + 1), KDL::Joint::RotZ),
                                  freeswing::to_kdl(f1_j2_),
                                  freeswing::to_kdl(Eigen::Isometry3d(f1_j2_.inverse())) * to_kdl(prox_)));
  chain_->addSegment(KDL::Segment("distal", KDL::Joint("J" + std::to_string(j2_ + 1), KDL::Joint::RotZ),
                                  KDL::Frame::Identity(), to_kdl(dist_)));

  active_lo_ = robot.joints()[active_].lower;
  active_hi_ = robot.joints()[active_].upper;
  active_joint_ = robot.joints()[active_];
  passive_joint_ = robot.joints()[passive_];
  dq_fail_ = dq.size() ? dq : Eigen::VectorXd::Zero(n);
  require(dq_fail_.size() == n, "dq: expected " + std::to_string(n) + " joint velocities, got " +
                                    std::to_string(dq.size()));
  require(dq_fail_.allFinite(), "dq: must be finite");
  // A bound on the speeds at failure (1e308 rad/s overflowed the active joint's ramp, whose
  // message named the internal "profile"): 1000 rad/s is far above any arm's joint.
  require(dq_fail_.cwiseAbs().maxCoeff() <= 1e3, "dq: joint velocities at failure must be at most 1000 rad/s "
                                                 "(57296 deg/s) in magnitude");
  if (!dq_fail_.isZero(0.0)) {
    // Momentum of the two free joints through the braking impulse: M_red v = (M_full dq)_{a,p}.
    const Eigen::MatrixXd Mf = freeswing::mass_matrix(robot, q);
    const Eigen::VectorXd p = Mf * dq_fail_;
    const Eigen::Vector2d v = mass_matrix(q(active_), q(passive_))
                                  .ldlt()
                                  .solve(Eigen::Vector2d(p(active_), p(passive_)));
    dqa0_ = v(0);
    dqp0_ = v(1);
  }
}

BodyInertia ReducedModel::active_body_world() const {
  const int j = active_;
  const Eigen::Isometry3d F1 = base_j1_ * rot_z(q0_(j1_));
  const Eigen::Isometry3d F = active_is_proximal() ? F1 : F1 * f1_j2_ * rot_z(q0_(j2_));
  (void)j;
  return transform(F, active_body());
}

BodyInertia ReducedModel::passive_body_world() const {
  const Eigen::Isometry3d F1 = base_j1_ * rot_z(q0_(j1_));
  const Eigen::Isometry3d F = active_is_proximal() ? F1 * f1_j2_ * rot_z(q0_(j2_)) : F1;
  return transform(F, passive_body());
}

// M (and dM/dq2) of the proximal/distal chain; everything in F1, where M depends on q2 only.
void ReducedModel::eval12(double q2, Eigen::Matrix2d& M, Eigen::Matrix2d* dM) const {
  const double cq = std::cos(q2), sq = std::sin(q2);
  const Eigen::Matrix3d& R12 = f1_j2_.linear();
  Eigen::Matrix3d R;  // R12 · Rz(q2)
  R.col(0) = cq * R12.col(0) + sq * R12.col(1);
  R.col(1) = cq * R12.col(1) - sq * R12.col(0);
  R.col(2) = R12.col(2);
  const double m = dist_.mass;
  const Eigen::Vector3d c = f1_j2_.translation() + R * dist_.com;
  const Eigen::Matrix3d Ic = R * dist_.inertia * R.transpose();
  const Eigen::Matrix3d I2o = about_origin(m, c, Ic);
  const Eigen::Vector3d& u = u_;
  const Eigen::Vector3d& v2 = v2_;
  // s^T I s' for twists s = (ω, v) at F1's origin: ω·(I_o ω' + m c×v') + v·(m v' − m c×ω').
  const Eigen::Vector3d Lu = I2o * u + m * c.cross(v2);
  M(0, 0) = I1o_(2, 2) + I2o(2, 2);
  M(0, 1) = M(1, 0) = Lu.z();
  M(1, 1) = u.dot(Lu) + v2.dot(m * v2 - m * c.cross(u));
  if (dM) {
    // d/dq2: dR = R·[e_z]×, so dc = R (e_z × c2), dIc = R (S I2 − I2 S) Rᵀ.
    Eigen::Matrix3d S;
    S << 0, -1, 0, 1, 0, 0, 0, 0, 0;
    const Eigen::Vector3d dc = R * Eigen::Vector3d::UnitZ().cross(dist_.com);
    const Eigen::Matrix3d dIc = R * (S * dist_.inertia - dist_.inertia * S) * R.transpose();
    const Eigen::Matrix3d dI2o = dIc + m * (2.0 * c.dot(dc) * Eigen::Matrix3d::Identity() -
                                            dc * c.transpose() - c * dc.transpose());
    const Eigen::Vector3d dLu = dI2o * u + m * dc.cross(v2);
    (*dM)(0, 0) = dI2o(2, 2);
    (*dM)(0, 1) = (*dM)(1, 0) = dLu.z();
    (*dM)(1, 1) = u.dot(dLu) - v2.dot(m * dc.cross(u));
  }
}

Eigen::Vector2d ReducedModel::gravity12(double q1, double q2) const {
  if (gravity_.isZero(0.0)) return Eigen::Vector2d::Zero();
  const Eigen::Matrix3d Rw1 = base_j1_.linear() * rot_z(q1).linear();
  const Eigen::Vector3d zw = base_j1_.linear().col(2);
  const Eigen::Matrix3d R = f1_j2_.linear() * rot_z(q2).linear();
  const Eigen::Vector3d c1 = Rw1 * prox_.com;                                   // from o
  const Eigen::Vector3d c2 = Rw1 * (f1_j2_.translation() + R * dist_.com);     // from o
  const Eigen::Vector3d uw = Rw1 * u_;
  const Eigen::Vector3d r2 = c2 - Rw1 * f1_j2_.translation();                   // from joint 2
  // G = ∂V/∂q with V = −Σ m g·c.
  Eigen::Vector2d G;
  G(0) = -gravity_.dot(zw.cross(prox_.mass * c1 + dist_.mass * c2));
  G(1) = -gravity_.dot(uw.cross(dist_.mass * r2));
  return G;
}

void ReducedModel::evaluate(double qa, double qp, double dqa, double dqp, Eigen::Matrix2d& M,
                            Eigen::Vector2d& hg) const {
  const bool ap = active_is_proximal();
  const double q1 = ap ? qa : qp, q2 = ap ? qp : qa;
  const double d1 = ap ? dqa : dqp, d2 = ap ? dqp : dqa;
  // The fitted trigonometric form (eval12 is the direct formula it is fitted to).
  const double c = std::cos(q2), s = std::sin(q2), c2 = c * c - s * s, s2 = 2 * s * c;
  const Eigen::Matrix<double, 5, 1> basis(1.0, c, s, c2, s2), dbasis(0.0, -s, c, -2 * s2, 2 * c2);
  const Eigen::Vector3d m = trig_ * basis, dm = trig_ * dbasis;
  Eigen::Matrix2d M12, dM;
  M12 << m(0), m(1), m(1), m(2);
  dM << dm(0), dm(1), dm(1), dm(2);
  // h = Ṁ q̇ − ½ ∂(q̇ᵀMq̇)/∂q, with M a function of q2 only.
  Eigen::Vector2d h12(dM(0, 0) * d1 * d2 + dM(0, 1) * d2 * d2,
                      0.5 * dM(1, 1) * d2 * d2 - 0.5 * dM(0, 0) * d1 * d1);
  h12 += gravity12(q1, q2);
  if (ap) {
    M = M12;
    hg = h12;
  } else {
    M << M12(1, 1), M12(0, 1), M12(1, 0), M12(0, 0);
    hg << h12(1), h12(0);
  }
}

Eigen::Matrix2d ReducedModel::mass_matrix(double qa, double qp) const {
  Eigen::Matrix2d M;
  Eigen::Vector2d hg;
  evaluate(qa, qp, 0, 0, M, hg);
  return M;
}

Eigen::Vector2d ReducedModel::bias(double qa, double qp, double dqa, double dqp) const {
  Eigen::Matrix2d M;
  Eigen::Vector2d hg;
  evaluate(qa, qp, dqa, dqp, M, hg);
  return hg - gravity_torque(qa, qp);
}

Eigen::Vector2d ReducedModel::gravity_torque(double qa, double qp) const {
  const bool ap = active_is_proximal();
  const Eigen::Vector2d g = gravity12(ap ? qa : qp, ap ? qp : qa);
  return ap ? g : Eigen::Vector2d(g(1), g(0));
}

double ReducedModel::kinetic_energy(double qa, double qp, double dqa, double dqp) const {
  const Eigen::Vector2d v(dqa, dqp);
  return 0.5 * v.dot(mass_matrix(qa, qp) * v);
}

// KDL references: joint order in the chain is (proximal, distal).
Eigen::Matrix2d ReducedModel::mass_matrix_kdl(double qa, double qp) const {
  const bool ap = active_is_proximal();
  KDL::ChainDynParam dyn(*chain_, freeswing::to_kdl(gravity_));
  KDL::JntSpaceInertiaMatrix H(2);
  dyn.JntToMass(ap ? jnt2(qa, qp) : jnt2(qp, qa), H);
  Eigen::Matrix2d M = H.data;
  if (!ap) M = Eigen::Matrix2d(M.reverse());
  return M;
}

Eigen::Vector2d ReducedModel::bias_kdl(double qa, double qp, double dqa, double dqp) const {
  const bool ap = active_is_proximal();
  KDL::ChainDynParam dyn(*chain_, freeswing::to_kdl(gravity_));
  KDL::JntArray c(2);
  dyn.JntToCoriolis(ap ? jnt2(qa, qp) : jnt2(qp, qa), ap ? jnt2(dqa, dqp) : jnt2(dqp, dqa), c);
  return ap ? Eigen::Vector2d(c(0), c(1)) : Eigen::Vector2d(c(1), c(0));
}

Eigen::Vector2d ReducedModel::gravity_torque_kdl(double qa, double qp) const {
  const bool ap = active_is_proximal();
  KDL::ChainDynParam dyn(*chain_, freeswing::to_kdl(gravity_));
  KDL::JntArray g(2);
  dyn.JntToGravity(ap ? jnt2(qa, qp) : jnt2(qp, qa), g);
  return ap ? Eigen::Vector2d(g(0), g(1)) : Eigen::Vector2d(g(1), g(0));
}

}  // namespace freeswing
