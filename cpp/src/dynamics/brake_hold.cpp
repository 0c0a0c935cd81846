#include "freeswing/dynamics/brake_hold.hpp"

#include "freeswing/core/error.hpp"

namespace freeswing {

BrakeHold::BrakeHold(const Robot& robot, int braked, const Eigen::Vector3d& gravity)
    : n_(robot.n()),
      braked_(braked),
      rne_(robot.chain(), KDL::Vector(gravity.x(), gravity.y(), gravity.z())),
      q_(n_),
      dq_(n_),
      ddq_(n_),
      tau_(n_),
      fext_(robot.chain().getNrOfSegments(), KDL::Wrench::Zero()) {
  require(braked >= 0 && braked < n_, "braked joint: out of range");
}

double BrakeHold::torque(const double* q, const double* dq, const double* ddq) {
  for (int i = 0; i < n_; ++i) q_(i) = q[i], dq_(i) = dq[i], ddq_(i) = ddq[i];
  dq_(braked_) = 0, ddq_(braked_) = 0;
  rne_.CartToJnt(q_, dq_, ddq_, fext_, tau_);
  return tau_(braked_);
}

}  // namespace freeswing
