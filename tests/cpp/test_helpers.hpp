#pragma once
#include <Eigen/Dense>
#include <functional>
#include <initializer_list>
#include <random>
#include <string>

#include "freeswing/core/error.hpp"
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

// The InputError's message f throws, or "(no error)".
inline std::string input_error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace freeswing::test
