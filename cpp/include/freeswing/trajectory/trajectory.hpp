#pragma once
// A Cartesian path of the locked arm (waypoints at a fixed end-effector attitude) turned into an
// executable joint trajectory (docs/method.md §7, past the paper):
//  1. dense points along each straight segment; at each, IK of the n−1 healthy joints by Newton
//     from the previous point's solution — one continuous branch by construction; a joint step
//     larger than `max_joint_step` (a branch jump or a near-singularity) is refined, and refused
//     if it persists;
//  2. each segment is timed rest-to-rest with a trapezoidal profile in its arc length s, scaled
//     so that |q'(s)|·ṡ ≤ v_max and |q'(s)|·|s̈| + |q''(s)|·ṡ² ≤ a_max for every joint (bounds of
//     q' and q'' measured on the dense points);
//  3. sampled every `dt`; the report carries the largest FK deviation from the path (at the
//     samples and midway between them, where a controller interpolating the samples goes) and
//     the largest velocity/acceleration ratio to the limits, measured by finite differences of
//     the samples (each interval, and from rest at both ends).
// Dense points (length / ds) and samples (duration / dt) are counted before they are made and
// refused above their caps (caps.hpp) with an InputError naming ds or dt.
#include <string>
#include <vector>

#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

struct TrajectoryOptions {
  double ds = 0.01;                       // m between dense IK points
  double max_joint_step = 2.0 * kRadPerDeg;  // rad, per dense step, any joint
  double dt = 0.05;                       // s, output sampling
  double default_max_velocity = 4.0 * kRadPerDeg;      // rad/s, for joints without a limit
  double default_max_acceleration = 2.0 * kRadPerDeg;  // rad/s², likewise
  double ik_tolerance = 1e-10;            // m and rad, Newton convergence
  double path_tolerance = 1e-3;           // m, stated tolerance of FK vs path, at and between samples
  double memory_cap_bytes = 2.0 * (1 << 30);  // the samples' memory (the run's budget)
};

struct Trajectory {
  TrajectoryOptions options;             // what it was computed with
  bool ok = false;
  std::string message;                   // why not, when !ok
  std::vector<double> t;                 // (T,) s
  std::vector<Eigen::VectorXd> q, qd, qdd;  // (T, n)
  std::vector<int> segment;              // (T,) waypoint segment of each sample
  double duration = 0;                   // s
  double max_path_error = 0;             // m: FK of samples vs the straight segments
  double max_attitude_error = 0;         // rad
  double max_velocity_ratio = 0;         // max |qd| / v_max over samples and joints (≤ 1)
  double max_acceleration_ratio = 0;     // likewise for qdd (finite differences)
  int dense_points = 0;
};

// q_start: full configuration at the first waypoint (its FK must be there); joint `locked`
// stays at q_start[locked]. attitude: the end-effector rotation to keep.
Trajectory joint_trajectory(const Robot& robot, int locked, const Eigen::VectorXd& q_start,
                            const std::vector<Eigen::Vector3d>& waypoints,
                            const Eigen::Matrix3d& attitude, const TrajectoryOptions& opt = {});

// One Newton solve of the healthy joints toward (p, R) from q (in place). Returns false if it
// does not converge within `iters` or leaves the joint limits.
bool track_pose(const Robot& robot, int locked, Eigen::VectorXd& q, const Eigen::Vector3d& p,
                const Eigen::Matrix3d& R, double tol, int iters = 30);

}  // namespace freeswing
