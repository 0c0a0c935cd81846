#pragma once
#include <Eigen/Dense>
#include <random>
#include <string>

#include "freeswing/core/robot.hpp"

namespace freeswing::test {

inline std::string data(const std::string& rel) { return std::string(FREESWING_DATA_DIR) + "/" + rel; }

inline Eigen::VectorXd random_q(const Robot& r, std::mt19937_64& g) {
  Eigen::VectorXd q(r.n());
  for (int i = 0; i < r.n(); ++i)
    q(i) = std::uniform_real_distribution<double>(r.joints()[i].lower, r.joints()[i].upper)(g);
  return q;
}

}  // namespace freeswing::test
