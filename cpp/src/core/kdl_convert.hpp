#pragma once
// Conversions between Eigen and KDL types (KDL is the reference; Eigen the fast path).
#include <Eigen/Dense>
#include <kdl/frames.hpp>
#include <kdl/rotationalinertia.hpp>

namespace freeswing {

inline KDL::Vector to_kdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

inline KDL::Rotation to_kdl(const Eigen::Matrix3d& R) {
  return KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                       R(2, 2));
}

inline KDL::Frame to_kdl(const Eigen::Isometry3d& T) {
  return KDL::Frame(to_kdl(Eigen::Matrix3d(T.linear())), to_kdl(Eigen::Vector3d(T.translation())));
}

inline KDL::RotationalInertia to_kdl_rot_inertia(const Eigen::Matrix3d& I) {
  return KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
}

inline Eigen::Vector3d to_eigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

inline Eigen::Matrix3d to_eigen(const KDL::Rotation& R) {
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = R(r, c);
  return M;
}

inline Eigen::Isometry3d to_eigen(const KDL::Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = to_eigen(F.M);
  T.translation() = to_eigen(F.p);
  return T;
}

}  // namespace freeswing
