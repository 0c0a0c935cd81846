// Robot file formats are a registry: a format registered at run time (its extension, its loader)
// is what Robot::from_file uses for its files, with no change elsewhere; the unknown-extension
// message lists every registered extension; a format that is one chain refuses a chain
// selection, naming the file; the built-in formats still load their files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "freeswing/core/error.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/robot_format.hpp"
#include "test_helpers.hpp"

using namespace freeswing;

namespace {

const auto message = test::input_error_message;

// A toy format: the file holds one number, the length L (m) of both links of a planar 2R arm.
Robot load_toy(const std::string& path, const ChainSelection&) {
  std::ifstream in(path);
  double L = NAN;
  in >> L;
  if (!(L > 0)) throw InputError(path + ": expected a link length > 0");
  Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
  P.translation() = Eigen::Vector3d(L, 0, 0);
  std::vector<Joint> joints(2);
  joints[0].name = "J1", joints[1].name = "J2";
  return Robot("toy", Eigen::Isometry3d::Identity(), {P, P}, {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()},
               std::vector<LinkInertia>(2), joints);
}

}  // namespace

TEST(RobotFormat, RegisteredAtRunTimeLoadsByItsExtension) {
  const auto names = [] {
    std::vector<std::string> v;
    for (const auto& f : robot_formats()) v.push_back(f.name);
    return v;
  };
  EXPECT_EQ(names(), (std::vector<std::string>{"yaml", "urdf"}));
  const std::string path = ::testing::TempDir() + "arm.toyrobot";
  std::ofstream(path) << "0.5\n";
  EXPECT_NE(message([&] { Robot::from_file(path); }).find("unknown robot file type"), std::string::npos);

  register_robot_format(RobotFormat{"toy", "a planar 2R arm", {".toyrobot"}, false, load_toy});
  EXPECT_EQ(names().back(), "toy");
  EXPECT_EQ(robot_format_for(path).name, "toy");
  const Robot r = Robot::from_file(path);
  ASSERT_EQ(r.n(), 2);
  EXPECT_EQ(r.name(), "toy");
  // Its forward kinematics is the planar 2R arm's: (L cos q1 + L cos(q1 + q2), L sin q1 + L sin(q1 + q2)).
  const double q[2] = {0.3, -1.1};
  const Frame F = fk(r, q);
  EXPECT_NEAR(F.p.x(), 0.5 * std::cos(0.3) + 0.5 * std::cos(0.3 - 1.1), 1e-12);
  EXPECT_NEAR(F.p.y(), 0.5 * std::sin(0.3) + 0.5 * std::sin(0.3 - 1.1), 1e-12);

  // One chain already: a chain selection is refused, naming the file.
  ChainSelection sel;
  sel.tip_link = "tip";
  const std::string e = message([&] { Robot::from_file(path, sel); });
  EXPECT_EQ(e.find(path), 0u) << e;
  EXPECT_NE(e.find("one chain already"), std::string::npos) << e;
  // The unknown-extension message lists the registered ones, the new one too.
  const std::string u = message([&] { Robot::from_file("arm.step"); });
  for (const char* ext : {".yaml", ".yml", ".urdf", ".xml", ".toyrobot"}) EXPECT_NE(u.find(ext), std::string::npos) << u;
  // The built-in formats still load their files.
  EXPECT_EQ(Robot::from_file(test::data("robots/ssrms_bupt.yaml")).n(), 7);
  EXPECT_EQ(Robot::from_file(test::data("robots/canadarm2.urdf")).n(), 7);
  EXPECT_NE(message([] { register_robot_format(RobotFormat{"bad", "", {}, false, load_toy}); }).find("extensions"),
            std::string::npos);
}
