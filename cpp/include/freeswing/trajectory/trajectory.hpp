#pragma once
// A Cartesian path of the locked arm (waypoints at a fixed end-effector attitude) turned into an
// executable joint trajectory (docs/method.md §7, past the paper):
//  1. dense points along each straight segment; at each, IK of the n−1 healthy joints by Newton
//     from the previous point's solution — one continuous branch by construction; a joint step
//     larger than `max_joint_step` (a branch jump or a near-singularity) is refined, and refused
//     if it persists;
//  2. each segment (the path's corners are stops) is timed rest-to-rest by the time-optimal law
//     in its arc length s (time_optimal.hpp, TOPP-RA on the dense points): every joint's speed
//     |q'_j|·ṡ, acceleration q'_j·s̈ + q''_j·ṡ² and, where the robot file gives torque limits, the
//     inverse-dynamics torque within the limits at every dense point;
//  3. sampled every `dt` (at most), each sample solved exactly on the path by Newton from the
//     dense points; speed and acceleration (finite differences of the samples: each interval,
//     central differences, and from rest at both ends) and, where the robot file gives torque
//     limits, the inverse-dynamics torque τ = M q̈ + h + g are checked against the limits, and a
//     segment that exceeds any is slowed down (time scaled) and resampled. `ok` means every
//     limit holds and FK follows the path within tolerance, at the samples and midway between
//     them (where a controller interpolating the samples goes).
// Dense points (length / ds) and samples (duration / dt) are counted before they are made and
// refused above their caps (caps.hpp) with an InputError naming ds or dt.
#include <string>
#include <vector>

#include "freeswing/core/joint_limits.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

// What the arm does at a corner of a joint-space path (a vertex of the planner's polyline): stop
// there (the samples stay on the certified segments), or blend it (a quadratic Bézier from
// blend_fraction × half the shorter adjacent segment before the vertex to as far after it; the
// caller certifies the samples' motion: the treatment checks it and falls back to stops).
// A Cartesian path's corners are stops either way.
enum class Corners { stop, blend };

struct TrajectoryOptions {
  double ds = 0.01;                       // m between dense IK points
  double max_joint_step = 2.0 * kRadPerDeg;  // rad, per dense step, any joint
  double dt = 0.05;                       // s, output sampling (at most)
  MotionLimits limits;                    // empty (n() == 0): motion_limits(robot)
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // m/s², base frame, for the torque check
  double ik_tolerance = 1e-10;            // m and rad, Newton convergence
  double path_tolerance = 1e-3;           // m, stated tolerance of FK vs path, at and between samples
  double limit_tolerance = 1e-6;          // relative: a ratio up to 1 + this counts as within
  double memory_cap_bytes = 2.0 * (1 << 30);  // the samples' memory (the run's budget)
  Corners corners = Corners::stop;        // a joint-space path's corners
  double blend_fraction = 0.5;            // (0, 1]: blend size, of half the shorter adjacent segment
};

struct Trajectory {
  TrajectoryOptions options;             // what it was computed with
  bool ok = false;
  std::string message;                   // why not, when !ok
  std::vector<double> t;                 // (T,) s
  std::vector<Eigen::VectorXd> q, qd, qdd;  // (T, n); qd, qdd by central differences of q
  std::vector<Eigen::VectorXd> tau;      // (T, n) N·m, inverse dynamics (0 for the locked joint)
  std::vector<int> segment;              // (T,) flight of each sample: the pieces between rests (a straight
                                         // run of waypoint segments; a blended joint path is one)
  double duration = 0;                   // s
  double max_path_error = 0;             // m: FK of samples vs the straight segments
  double max_attitude_error = 0;         // rad
  double max_velocity_ratio = 0;         // max |qd| / v_max over samples and joints
  double max_acceleration_ratio = 0;     // likewise for qdd
  double max_torque_ratio = NAN;         // max |τ| / τ_max over joints with a torque limit (NaN: none)
  Eigen::VectorXd peak_torque;           // N·m per joint
  int dense_points = 0;
  int slowdowns = 0;                     // resampling rounds needed to meet the limits
  bool joint_path = false;               // true: joint_path_trajectory (a joint-space planner's path)
  double time_law_duration = 0;          // s: the time-optimal laws' total (before any slow-down of the samples)
  double lower_bound = 0;                // s: rest-to-rest lower bound of any timing of the written joint path
  bool corners_blended = false;          // a joint-space path flown through blended corners (no rests)
  std::int64_t samples_as_read = -1;     // t's size, read back from summary.json (t is not in it)
  // Where a Cartesian path could not be followed on one IK branch (the message says why), m;
  // NaN otherwise.
  Eigen::Vector3d unfollowed_at = Eigen::Vector3d::Constant(NAN);
};

// q_start: full configuration at the first waypoint (its FK must be there); joint `locked`
// stays at q_start[locked]. attitude: the end-effector rotation to keep.
Trajectory joint_trajectory(const Robot& robot, int locked, const Eigen::VectorXd& q_start,
                            const std::vector<Eigen::Vector3d>& waypoints,
                            const Eigen::Matrix3d& attitude, const TrajectoryOptions& opt = {});

// A joint-space planner's path (configurations; joint `locked` fixed) as the arm executes it:
// each straight joint-space segment is one synchronised rest-to-rest move (SyncedMove: every
// joint starts and stops together, within its speed and acceleration limits), sampled every `dt`
// (at most) and checked like joint_trajectory's samples (finite differences, interval speeds,
// inverse-dynamics torque; a segment over a limit is slowed down). Every sample lies on the
// path's segments, so a certificate of the path's motion holds for the samples. ds,
// max_joint_step and ik_tolerance are not used. For this trajectory max_path_error and
// max_attitude_error are the end pose's distance to (goal, goal_attitude): ok needs them within
// path_tolerance and kGoalAttitudeTolerance.
inline constexpr double kGoalAttitudeTolerance = 1e-4;  // rad
Trajectory joint_path_trajectory(const Robot& robot, int locked, const std::vector<Eigen::VectorXd>& path,
                                 const Eigen::Vector3d& goal, const Eigen::Matrix3d& goal_attitude,
                                 const TrajectoryOptions& opt = {});

// One Newton solve of the healthy joints toward (p, R) from q (in place). Returns false if it
// does not converge within `iters` or leaves the joint limits.
bool track_pose(const Robot& robot, int locked, Eigen::VectorXd& q, const Eigen::Vector3d& p,
                const Eigen::Matrix3d& R, double tol, int iters = 30);

// Central-difference rates of a sampled joint series (rows = samples, possibly unequal steps);
// the first and last rows get zero (the motions here start and end at rest).
void central_differences(const std::vector<double>& t, const std::vector<Eigen::VectorXd>& q,
                         std::vector<Eigen::VectorXd>& qd, std::vector<Eigen::VectorXd>& qdd);

}  // namespace freeswing
