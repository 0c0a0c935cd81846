#pragma once
#include <Eigen/Dense>
#include <initializer_list>
#include <random>
#include <string>

#include "freeswing/core/robot.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing::test {

inline std::string data(const std::string& rel) { return std::string(FREESWING_DATA_DIR) + "/" + rel; }

// A configuration written in degrees, as radians.
inline Eigen::VectorXd deg(std::initializer_list<double> v) {
  Eigen::VectorXd q(v.size());
  int i = 0;
  for (double x : v) q(i++) = x * kRadPerDeg;
  return q;
}

inline Eigen::VectorXd random_q(const Robot& r, std::mt19937_64& g) {
  Eigen::VectorXd q(r.n());
  for (int i = 0; i < r.n(); ++i)
    q(i) = std::uniform_real_distribution<double>(r.joints()[i].lower, r.joints()[i].upper)(g);
  return q;
}

}  // namespace freeswing::test
