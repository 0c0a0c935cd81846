#pragma once
// The time-optimal time law along a geometric path q(s) (TOPP-RA: Pham & Pham, "A new approach to
// time-optimal path parameterization based on reachability analysis", IEEE T-RO 34(3), 2018).
//
// On a grid s_0 < … < s_N the unknowns are x_i = ṡ² at s_i and u_i = s̈ on [s_i, s_{i+1}]
// (x_{i+1} = x_i + 2 Δ_i u_i: constant s̈ per interval). Every limit at a grid point is linear in
// (u, x): a joint speed gives x ≤ (v_max / |q'_j|)², a joint acceleration |q'_j u + q''_j x| ≤ a_max,
// a torque τ = M (q' u + q'' x) + h(q, q') x + g within ±τ_max. The backward pass computes the
// controllable sets K_i (the x_i from which rest at s_N is reachable within every limit), the
// forward pass takes the largest u at each point that stays in K_{i+1}: the time-optimal law on
// the grid, starting and ending at rest (Pham & Pham, Theorem 1).
//
// Each per-point problem has two variables: its feasible set is a convex polygon, and the
// extreme x of it is found exactly by Newton's method on the convex piecewise-linear function
// max(lower bounds on u) − min(upper bounds on u) of x (no general LP solver).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "freeswing/core/joint_limits.hpp"
#include "freeswing/ik/locked_arm.hpp"

namespace freeswing {

// The limits at the grid points: per point, x ≤ x_max and rows lo ≤ a·u + b·x ≤ hi.
struct PathLimits {
  std::vector<double> s;       // (N+1) grid, increasing
  std::vector<double> x_max;   // (N+1) ṡ² bound (speed limits); INFINITY: none
  int rows = 0;                // two-sided rows per point
  Eigen::MatrixXd a, b, lo, hi;  // (rows, N+1)
};

// What the law is computed against: joint speed and acceleration limits (and torque, where
// `torque_arm` is given and lim.has_torque) at every grid point, from q, q' = dq/ds, q'' at the
// grid points (columns; every joint of the robot, joint `locked` ignored). The limits are scaled
// by `scale` (< 1 leaves room for what happens between grid points).
PathLimits joint_path_limits(const std::vector<double>& s, const Eigen::MatrixXd& q, const Eigen::MatrixXd& dq,
                             const Eigen::MatrixXd& ddq, const MotionLimits& lim, int locked,
                             LockedArm* torque_arm, double scale = 1.0);

struct TimeLaw {
  bool ok = false;
  std::string message;        // why not (a limit no speed meets: gravity above a torque limit)
  std::vector<double> s, x, u, t;  // grid, ṡ², s̈ per interval (N), time at each grid point
  double duration = 0;
  // s, ṡ, s̈ at time t (clamped to [0, duration]); `hint`: an interval index to start the search
  void at(double t, double& s, double& sd, double& sdd, size_t* hint = nullptr) const;
};

// The time-optimal law over the grid, at rest at both ends (x_0 = x_N = 0).
TimeLaw time_optimal_law(const PathLimits& P);

// Rest-to-rest lower bound of any timing of a path whose joint j moves a total variation V_j:
// max_j of the trapezoid time V/v + v/a (2 √(V/a) when V < v²/a).
double rest_to_rest_lower_bound(const Eigen::VectorXd& variation, const MotionLimits& lim, int locked);

}  // namespace freeswing
