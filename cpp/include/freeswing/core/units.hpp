#pragma once
// Units at the edges: radians, metres, seconds inside; degrees only where a name says `_deg`.
// The two conversions, named by direction, so that no file has its own ambiguous `kDeg`.
#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace freeswing {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;  // degrees × kRadPerDeg = radians
constexpr double kDegPerRad = 180.0 / kPi;  // radians × kDegPerRad = degrees

constexpr double deg_to_rad(double deg) { return deg * kRadPerDeg; }
constexpr double rad_to_deg(double rad) { return rad * kDegPerRad; }

// A joint vector (rad) as degrees, for the `_deg` fields the JSON writers emit.
inline std::vector<double> rad_to_deg(const Eigen::VectorXd& q) {
  std::vector<double> v(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) v[i] = rad_to_deg(q(i));
  return v;
}

}  // namespace freeswing
