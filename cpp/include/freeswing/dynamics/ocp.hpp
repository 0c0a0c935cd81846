#pragma once
// Several healthy joints at once drive the free-swinging one (docs/dynamics.md, "ocp: several
// joints by optimal control"): the controller `ocp` of the registry (controller.hpp). The other
// healthy joints stay braked. Its problem is stated on the whole arm (not on a ReducedModel):
//   - the full n-joint dynamics (chain_rnea.hpp, differentiated by CasADi's AD); the failed joint
//     unactuated, only its viscous friction −μ q̇p acting on it;
//   - direct multiple shooting over N intervals of a free duration T: state (q, q̇ of the active
//     and passive joints, q̈ of the active ones), control the active joints' jerk (held per
//     interval, so accelerations are continuous); RK4 within each interval;
//   - from the state at failure to the brake instant T: passive at the target with zero rate;
//     the active joints may still move at T but must be able to stop within their position limits
//     at their acceleration limit (|v|·v ≤ 2 a (room to the limit)); every active joint's position,
//     speed, acceleration and torque limits are constraints at every node;
//   - objective T + w ∫ Σ (q̈_j / a_max,j)² dt (w = the `effort_weight` parameter);
//   - solved by IPOPT (bundled with CasADi), warm-started from a single-joint motion when given.
// The written motion is not the solver's states: the active joints track the solution's
// reference by computed torque on the full KDL model (OcpSim below), the passive joint swings
// freely under that model, and is braked at T when within tol_q, tol_v of the target.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "freeswing/core/robot.hpp"
#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing {

struct SeveralJointsProblem {
  const Robot* robot = nullptr;
  int failed = 0;                       // 0-based
  Eigen::VectorXd q, dq;                // the whole arm at failure (dq empty: at rest)
  std::vector<int> active;              // 0-based healthy joints that move; the others stay braked
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  double target = 0;                    // rad, the passive joint's brake angle
  PassiveOptions o;                     // dt, tol_q, tol_v, t_max, record_dt, limit_margin, params, gains
  double friction = 0;                  // N·m·s/rad on the passive joint (resolved)
  Eigen::VectorXd max_velocity, max_acceleration, max_torque;  // per joint (rad/s, rad/s², N·m; 0 = none)
  // A single-joint motion to warm-start from (its series; its active joint must be in `active`).
  const PassiveResult* warm = nullptr;
  int warm_active = -1;
};

// What the solver did, beside the PassiveResult of the simulated motion.
struct OcpReport {
  std::string status;        // IPOPT's return status
  int iterations = 0;
  double duration = NAN;     // s, the solution's T
  double objective = NAN;
  double solve_seconds = NAN;  // CPU of building + solving
  bool warm_started = false;
  int intervals = 0;
};

// Solves and simulates; the result's series carries every joint (Series::Q, dQ, Tau). Throws
// InputError when IPOPT finds no feasible motion or the simulated one misses the target.
PassiveResult ocp_adjust(const SeveralJointsProblem& p, OcpReport* report = nullptr);

}  // namespace freeswing
