#pragma once
// Several healthy joints braked in motion together (docs/dynamics.md, "Several joints braked in
// motion: cruise"): the controller `cruise` of the registry (controller.hpp) and the several-joint
// band of reachable_bands(). For the passive joint p,
//   μ Δq_p = p_p(0) − p_p(T) + ∫ ∂T/∂q_p dt,   p_p(T) = Σ_j M_pj(q(T)) q̇_j(T) when braked at rest,
// so braked while every healthy joint j still moves at its speed limit in the sign of M_pj, the
// shift reaches about Σ_j |M_pj| v_j / μ, the sum over the joints (one joint at a time reaches its
// own term only). The motion:
//   - every active joint j ramps at its acceleration limit from its rate at failure to the cruise
//     speed c·s_j·v_j (s_j = sign M_pj at failure, 0 where its coupling is negligible; one common
//     fraction c in [−1, 1]) and holds it; the other healthy joints stay braked;
//   - the passive joint swings freely (its friction only) on the whole arm's dynamics, the active
//     joints following their reference exactly by computed torque (chain_rnea on the full model);
//   - it is braked the first instant it is at rest (|q̇_p| < tol_v) once every ramp is over; then
//     each active joint stops at its acceleration limit, which must keep it within its position
//     limits (checked at every step of the cruise).
// c is found by a root search on the simulated rest angle (as pd-shooting's in-motion mode).
#include <Eigen/Dense>
#include <vector>

#include "freeswing/core/robot.hpp"
#include "freeswing/dynamics/ocp.hpp"
#include "freeswing/dynamics/reachable_band.hpp"
#include "freeswing/dynamics/underactuated.hpp"

namespace freeswing {

// The active and passive joints' rates once every other healthy joint is braked at failure: the
// free joints' generalized momenta are kept (a brake's impulse acts on its own joint only).
// Zero entries for the braked joints; zero everywhere when p.dq is empty or zero.
Eigen::VectorXd free_joint_rates(const SeveralJointsProblem& p);

// The angle (rad) at which the passive joint comes to rest with every active joint cruising at the
// fraction c of its speed limit (above), simulated at step dt. NaN when it does not within t_max,
// meets its own limits, or an active joint could no longer stop within its limits (*left set then).
double several_cruise_settling_angle(const SeveralJointsProblem& p, double c, double dt, bool tracked = false,
                                    bool* left = nullptr);

// Those rest angles over `samples` (odd, ≥ 3) fractions c evenly in [−1, 1] of both families
// (signs fixed and tracked), as intervals (consecutive finite ones of a family form a run; c = 0
// is holding still). Empty without friction.
AngleIntervals several_cruise_band(const SeveralJointsProblem& p, int samples, double dt);

// The controller `cruise`: c by a root search, then the motion simulated at p.o.dt and written for
// every joint (Series::Q, dQ, Tau). What it cannot do is a refusal in the result.
PassiveResult cruise_adjust(const SeveralJointsProblem& p);

// The passive joint is cyclic for the joints `moving` with it: proximal to all of them (they and it
// turn the distal bodies rigidly about its axis) or the last joint, and nothing in the two-joint
// model with any of them depends on its angle (passive_is_cyclic: in orbit or gravity along its
// axis; an axisymmetric last link). Then rest to rest cannot move it, and cruise is what can.
bool passive_cyclic_with(const Robot& robot, int failed, const std::vector<int>& moving, const Eigen::VectorXd& q,
                         const Eigen::Vector3d& gravity, const Eigen::VectorXd& dq);

// A necessary condition on any motion of a cyclic passive joint p (passive_is_cyclic) braked at
// rest at T, the joints in `active` within their speed limits v (rad/s, per joint of the arm):
//   |q_p(T) − rest| = |p_p(T)| / μ ≤ Σ_j v_j M̄_pj / μ,   rest = q_p(0) + p_p(0)/μ,
// with M̄_pj = Σ_{l ≥ max(p, j)} (m_l d_pl d_jl + λ_max(I_l)) ≥ |M_pj(q)| at every q (link l adds
// m_l (z_p × r_pl)·(z_j × r_jl) + z_pᵀ I_l z_j to M_pj), d_il the chain's length from joint i's
// axis to link l's COM (the fixed offsets between them and the COM's offset). Returns that bound (rad).
double cyclic_reach_bound(const Robot& robot, int failed, const std::vector<int>& active, const Eigen::VectorXd& v,
                          double mu);

}  // namespace freeswing
