#pragma once
// The lock angles each healthy joint can bring the free-swinging joint to rest at, from the state
// at failure and within that joint's limits (docs/dynamics.md, "Reachable bands"): what the
// treatment reports per healthy joint and what the lock-angle study can be restricted to
// (LockAngleOptions' reachable_bands takes band_union()'s output as it is).
#include <Eigen/Dense>
#include <string>
#include <utility>
#include <vector>

#include "freeswing/core/joint_limits.hpp"
#include "freeswing/core/robot.hpp"
#include "freeswing/dynamics/reduced_model.hpp"
#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing {

// Closed intervals [lo, hi] of the passive joint's angle, rad, sorted and disjoint.
using AngleIntervals = std::vector<std::pair<double, double>>;

// Sorts and merges overlapping (or touching within `gap` rad) intervals.
AngleIntervals merge_intervals(AngleIntervals v, double gap = 0.0);

// Where the passive joint of m comes to rest (rad) over pd-shooting's set-points of the active
// joint: `samples` set-points evenly over the active joint's limits within ±180° of its angle at
// failure, each simulated (settling_angle); consecutive set-points whose whole motion keeps the
// limits form one run, and the settling angles over a run (continuous in the set-point) span
// one interval. Unless o.brake is "settled", the angles where the passive joint comes to rest
// while the active joint cruises (cruise_settling_angle over samples/2 cruise speeds within its
// speed limit, braked in motion) are added; "in-motion" keeps only those. Clipped to the passive
// joint's limits. A cyclic passive joint (passive_is_cyclic) comes to rest at the one angle
// natural_rest_angle rest to rest; without friction the set is empty (nothing comes to rest).
// o: the PassiveOptions of the stage (friction, dt, t_max, the active joint's rate limits).
AngleIntervals reachable_band(const ReducedModel& m, const PassiveOptions& o, int samples = 49);

struct ActiveJointBand {
  int joint = 0;               // 0-based active joint (the first of `joints` when several)
  std::vector<int> joints;     // several joints at once (the cruise band, several_cruise.hpp); empty: `joint` alone
  AngleIntervals intervals;    // rad
  std::string note;            // why empty or a single angle ("cyclic", "no friction", a refusal)
};

// "J3", or "J2+J3+J5" for several joints at once (summary.json's active_joint of a band).
std::string band_label(const ActiveJointBand& b);

// reachable_band for every healthy joint as the active one, the scenario's rate limits applied
// to each (limits: motion_limits of the robot and the scenario). For a passive joint cyclic with
// every healthy joint (passive_cyclic_with), unless o.brake is "settled", one more band last:
// every healthy joint at once braked in motion (several_cruise_band over samples/2 fractions of
// their speed limits), what the controller `cruise` flies.
std::vector<ActiveJointBand> reachable_bands(const Robot& robot, int failed, const Eigen::VectorXd& q,
                                             const Eigen::VectorXd& dq, const Eigen::Vector3d& gravity,
                                             const PassiveOptions& o, const MotionLimits& limits,
                                             int samples = 49);

// The union over every joint's band: the lock angles some single active joint reaches.
AngleIntervals band_union(const std::vector<ActiveJointBand>& bands);

}  // namespace freeswing
