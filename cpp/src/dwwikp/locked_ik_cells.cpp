#include "dwwikp/locked_ik_cells.hpp"

#include <memory>
#include <mutex>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/ik/ik.hpp"

namespace freeswing {

LockedCellSolver::LockedCellSolver(const Robot& robot, int failed_joint, double locked_angle,
                                   const Eigen::Matrix3d& attitude, double char_length,
                                   const IkpiNormalization& norm, const IkOptions& ik)
    : robot_(robot), failed_(failed_joint), locked_angle_(locked_angle), R_(attitude),
      char_length_(char_length), norm_(norm), ik_(ik) {}

const WristDistanceBounds& LockedCellSolver::reach() const {
  // Built on first use (the branch map never needs it): a few ms to tens of ms per chain.
  std::call_once(reach_once_, [this] {
    const ReducedChain c = reduce_chain(robot_, failed_, locked_angle_);
    double scale = 0;
    for (int k = 0; k <= c.m; ++k) scale += c.A[k].p.norm();
    reach_ = wrist_distance_bounds(c, 1e-3 * scale);
  });
  return reach_;
}

std::vector<Eigen::VectorXd> LockedCellSolver::solutions(const Eigen::Vector3d& centre) const {
  Frame pose;
  pose.R = R_;
  pose.p = centre;
  IkSolutions s;
  ik_locked(robot_, failed_, locked_angle_, pose, s, ik_);
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < s.size(); ++i) out.emplace_back(Eigen::Map<const Eigen::VectorXd>(s[i], robot_.n()));
  return out;
}

void LockedCellSolver::solve_all(const Eigen::Vector3d* centres, std::int64_t N, IkBatch& b) const {
  // One batched IK call for the chunk (parallel inside, output grouped by input in input order).
  std::vector<Frame> poses(N);
  for (std::int64_t i = 0; i < N; ++i) {
    poses[i].R = R_;
    poses[i].p = centres[i];
  }
  const std::vector<double> angles(N, locked_angle_);
  ik_locked_batch(robot_, failed_, angles.data(), poses.data(), N, b, ik_);
}

void LockedCellSolver::solve(const Eigen::Vector3d* centres, std::int64_t N, CellResult* out,
                             const CollisionWorld* collision) const {
  // Only the centres the locked chain can reach (kept in input order) are solved.
  std::vector<Eigen::Vector3d> kept;
  std::vector<std::int64_t> cell;
  kept.reserve(N);
  cell.reserve(N);
  const WristDistanceBounds& reach = this->reach();
  for (std::int64_t i = 0; i < N; ++i) {
    Frame pose;
    pose.R = R_;
    pose.p = centres[i];
    if (!reach.admits(pose)) continue;
    kept.push_back(centres[i]);
    cell.push_back(i);
  }
  IkBatch b;
  if (!kept.empty()) solve_all(kept.data(), static_cast<std::int64_t>(kept.size()), b);
  for (std::int64_t& k : b.index) k = cell[k];
  const std::int64_t M = b.size();
  const int n = robot_.n();
  const JointMask mask = JointMask(1u) << failed_;
  std::vector<DegradedIndices> d(M);
  std::vector<double> u(M);
  std::vector<std::uint8_t> hit(M, 0);
  const CollisionWorld* cw = collision && collision->active() ? collision : nullptr;
#pragma omp parallel
  {
    std::unique_ptr<CollisionQuery> cq = cw ? std::make_unique<CollisionQuery>(*cw) : nullptr;
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < M; ++s) {
      d[s] = degraded_indices(robot_, b.q.data() + s * n, mask, char_length_);
      u[s] = ikpi(d[s], norm_);
      if (cq) hit[s] = cq->collides(b.q.data() + s * n);
    }
  }
  for (std::int64_t s = 0; s < M; ++s) {  // in solver order: the first solution wins a tie
    CellResult& r = out[b.index[s]];
    if (hit[s]) {
      ++r.solutions, ++r.colliding;
      continue;
    }
    if (r.solutions == r.colliding || u[s] < r.ikpi) {
      r.ikpi = u[s];
      r.indices = d[s];
      r.best = r.solutions;
    }
    ++r.solutions;
  }
  for (size_t k = 0; k < kept.size(); ++k) {  // a continuum is one family, whatever its sampling
    CellResult& r = out[cell[k]];
    if (!b.continuum[k] || r.solutions == 0) continue;
    r.continuum = true;
    r.colliding = r.colliding == r.solutions ? 1 : 0;
    r.solutions = 1;
  }
}

}  // namespace freeswing
