#pragma once
// The motion limits every commanded motion respects (the passive stage's active joint, the
// healthy-joint stage, every trajectory), and joint differences taken the short way.
//
// Where they come from, per joint:
//   speed:        the robot file's; otherwise kDefaultMaxVelocity (4°/s, the SSRMS joint speed);
//   acceleration: the robot file's; otherwise the joint's speed limit / kDefaultRampTime (full
//                 speed in 2 s: 2°/s² at 4°/s; URDF has no acceleration limits, so every URDF
//                 arm gets this, scaled to its own speed limits);
//   torque:       the robot file's (URDF effort, YAML max_torque_nm); no default: not checked
//                 where the file is silent;
//   brake torque: the torque a joint's brake holds once engaged (YAML brake_torque_nm; URDF has
//                 no such element): the robot file's, or the scenario's where the file is silent
//                 (a scenario value can only lower the file's); no default: not checked.
// A scenario may set speed/acceleration limits for all joints or per joint: a value replaces the
// default, and can only tighten a limit the robot file gives (the file is the law).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "freeswing/core/robot.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

constexpr double kDefaultMaxVelocity = 4.0 * kRadPerDeg;  // rad/s
constexpr double kDefaultRampTime = 2.0;                    // s, default a_max = v_max / this

// Scenario limits: empty = none; one value = every joint; n values = per joint (rad/s, rad/s²;
// a value <= 0 or NaN in a per-joint list = none for that joint).
struct LimitOverrides {
  std::vector<double> max_velocity, max_acceleration;
  std::vector<double> brake_torque;  // N·m (scenario limits.brake_torque_nm)
};

struct MotionLimits {
  Eigen::VectorXd velocity;       // rad/s, > 0
  Eigen::VectorXd acceleration;   // rad/s², > 0
  Eigen::VectorXd torque;         // N·m, 0 = not given (not checked)
  Eigen::VectorXd brake_torque;   // N·m a braked joint's brake holds, 0 = not given (not checked)
  std::vector<std::string> velocity_source, acceleration_source;  // "file", "scenario", "default"
  std::vector<std::string> brake_torque_source;                   // "file", "scenario", "" (none)
  int n() const { return static_cast<int>(velocity.size()); }
  bool has_torque(int i) const { return torque(i) > 0; }
  bool has_brake_torque(int i) const { return brake_torque.size() > i && brake_torque(i) > 0; }
};

// Speed and acceleration limits of one joint, with scenario values (NaN = none).
void rate_limits(const Joint& joint, double scenario_velocity, double scenario_acceleration, double& velocity,
                 double& acceleration, std::string* velocity_source = nullptr,
                 std::string* acceleration_source = nullptr);

// Throws InputError (naming `what`) for a malformed override (wrong count, negative, NaN).
MotionLimits motion_limits(const Robot& robot, const LimitOverrides& overrides = {},
                           const std::string& what = "limits");

// to − from taken the short way (mod 2π) among the angles equivalent to `to` that lie within
// [lo, hi]; if `to` has no equivalent there, to − from itself.
double joint_delta(double from, double to, double lo, double hi);

// Per-joint short-way differences q_to − q_from within the robot's joint limits.
Eigen::VectorXd joint_motion(const Robot& robot, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to);

}  // namespace freeswing
