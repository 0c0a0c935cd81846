#include "freeswing/ik/locked_arm.hpp"

#include <kdl/segment.hpp>

#include "freeswing/core/error.hpp"
#include "core/kdl_convert.hpp"

namespace freeswing {

LockedArm::LockedArm(const Robot& robot, int locked, double angle, const Eigen::Vector3d& gravity)
    : dof_(robot.n() - 1), locked_(locked), angle_(angle) {
  require(robot.n() >= 2, "robot: locking a joint needs at least two joints");
  require(locked >= 0 && locked < robot.n(), "locked_joint: out of range");
  require(std::isfinite(angle), "lock angle: must be finite");
  require(gravity.allFinite(), "gravity: must be finite");
  chain_ = std::make_unique<KDL::Chain>();
  const KDL::Chain& full = robot.chain();
  int joint = 0;
  for (unsigned s = 0; s < full.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = full.getSegment(s);
    if (seg.getJoint().getType() == KDL::Joint::Fixed) {
      chain_->addSegment(seg);
      continue;
    }
    if (joint == locked) {
      // Same tip frame and inertia; the joint rotation is folded into the fixed transform.
      chain_->addSegment(KDL::Segment(seg.getName(), KDL::Joint(seg.getJoint().getName(), KDL::Joint::Fixed),
                                      seg.pose(angle), seg.getInertia()));
    } else {
      chain_->addSegment(seg);
      free_.push_back(joint);
    }
    ++joint;
  }
  has_gravity_ = !gravity.isZero(0.0);
  dyn_ = std::make_unique<KDL::ChainDynParam>(*chain_, to_kdl(gravity));
  q_.resize(dof_);
  dq_.resize(dof_);
  c_.resize(dof_);
  g_.resize(dof_);
  H_.resize(dof_);
}

Eigen::VectorXd LockedArm::full(const double* qf) const {
  Eigen::VectorXd q(dof_ + 1);
  for (int i = 0; i < dof_; ++i) q(free_[i]) = qf[i];
  q(locked_) = angle_;
  return q;
}

void LockedArm::evaluate(const double* qf, const double* dqf, MatJ& M, VecJ& h, VecJ& g) {
  for (int i = 0; i < dof_; ++i) {
    q_(i) = qf[i];
    dq_(i) = dqf[i];
  }
  dyn_->JntToMass(q_, H_);
  dyn_->JntToCoriolis(q_, dq_, c_);
  M.resize(dof_, dof_);
  h.resize(dof_);
  g.resize(dof_);
  for (int i = 0; i < dof_; ++i) {
    h(i) = c_(i);
    for (int j = 0; j < dof_; ++j) M(i, j) = H_(i, j);
  }
  if (has_gravity_) {
    dyn_->JntToGravity(q_, g_);
    for (int i = 0; i < dof_; ++i) g(i) = g_(i);
  } else {
    g.setZero();
  }
}

double LockedArm::kinetic_energy(const double* qf, const double* dqf) {
  MatJ M;
  VecJ h, g;
  evaluate(qf, dqf, M, h, g);
  Eigen::Map<const Eigen::VectorXd> v(dqf, dof_);
  return 0.5 * v.dot(M * v);
}

}  // namespace freeswing
