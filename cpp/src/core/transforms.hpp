#pragma once
// Elementary homogeneous transforms (radians, metres) used by the DH and URDF loaders.
#include <Eigen/Geometry>

namespace freeswing {

inline Eigen::Isometry3d rot_z(double t) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()));
}
inline Eigen::Isometry3d rot_x(double t) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitX()));
}
inline Eigen::Isometry3d trans(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// Standard DH: Rz(θ)·Tz(d)·Tx(a)·Rx(α) (the joint's Rz(q) is applied before it).
inline Eigen::Isometry3d dh_standard(double theta, double d, double a, double alpha) {
  return rot_z(theta) * trans(0, 0, d) * trans(a, 0, 0) * rot_x(alpha);
}

// Roll-pitch-yaw (URDF convention, fixed axes x then y then z): R = Rz(y)·Ry(p)·Rx(r).
inline Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

inline Eigen::Isometry3d xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& r) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rpy(r.x(), r.y(), r.z());
  T.translation() = xyz;
  return T;
}

}  // namespace freeswing
