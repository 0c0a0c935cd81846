#pragma once
// Fixed-attitude cells of the DWWIKP: for each cell centre p, every IK solution of the arm with
// its failed joint locked that reaches the pose (attitude at failure, p), and the minimum IKPI
// over them. This is the one place the map calls the inverse kinematics.
#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <mutex>
#include <vector>

#include "ik/chain_reach.hpp"
#include "freeswing/ik/ik.hpp"
#include "freeswing/dwwikp/ikpi.hpp"

namespace freeswing {

class CollisionWorld;

struct CellResult {
  int solutions = 0;                                         // IK solutions at the centre
  int colliding = 0;                                         // of those, colliding (dropped)
  double ikpi = std::numeric_limits<double>::quiet_NaN();    // min over the free solutions
  DegradedIndices indices;                                   // of the minimizing solution
  int best = -1;                                             // its index in solver order
  // The centre's solutions are a self-motion continuum: ONE family (docs/method.md §6), so
  // solutions = 1 and colliding = 1 only if every sample collides; ikpi stays the minimum over
  // the family's free samples.
  bool continuum = false;
};

class LockedCellSolver {
 public:
  LockedCellSolver(const Robot& robot, int failed_joint, double locked_angle,
                   const Eigen::Matrix3d& attitude, double char_length,
                   const IkpiNormalization& norm, const IkOptions& ik = {});

  // Results for N centres (parallel inside; the first solution in solver order wins a tie).
  // Solutions that collide in `collision` (may be null) are counted and left out of the minimum.
  // A centre whose wrist point lies outside the locked chain's provable reach (reach()) has no
  // solution and is not solved.
  void solve(const Eigen::Vector3d* centres, std::int64_t N, CellResult* out,
             const CollisionWorld* collision = nullptr) const;

  // Every solution at N centres in one batched IK call: b.q (M × n) grouped by centre in input
  // order (b.index[s] = its centre), solver order within a centre. Deterministic for any thread
  // count. The fixed-attitude minimum (solve) and the branch map (dwwikp_branch.cpp) use it.
  void solve_all(const Eigen::Vector3d* centres, std::int64_t N, IkBatch& b) const;

  // The wrist-distance bounds of the locked chain (ik/chain_reach.hpp).
  const WristDistanceBounds& reach() const;

  // Every solution at one centre, rows of n joint angles (rad), in solver order.
  std::vector<Eigen::VectorXd> solutions(const Eigen::Vector3d& centre) const;

 private:
  const Robot& robot_;
  int failed_;
  double locked_angle_;
  Eigen::Matrix3d R_;
  double char_length_;
  IkpiNormalization norm_;
  IkOptions ik_;
  mutable WristDistanceBounds reach_;
  mutable std::once_flag reach_once_;
};

}  // namespace freeswing
