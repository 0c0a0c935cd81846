#include "freeswing/locked_ik_cells.hpp"

#include "freeswing/error.hpp"

namespace freeswing {

LockedCellSolver::LockedCellSolver(const Robot& robot, int failed_joint, double locked_angle,
                                   const Eigen::Matrix3d& attitude, double char_length,
                                   const IkpiNormalization& norm)
    : robot_(robot), failed_(failed_joint), locked_angle_(locked_angle), R_(attitude),
      char_length_(char_length), norm_(norm) {}

// Pending issue 3 (the all-solutions locked-joint IK, branch `ik`).
std::vector<Eigen::VectorXd> LockedCellSolver::solutions(const Eigen::Vector3d&) const {
  throw InputError("mode: fixed-attitude needs the locked-joint inverse kinematics (issue 3), "
                   "not in this build yet; use mode monte-carlo");
}

void LockedCellSolver::solve(const Eigen::Vector3d* centres, std::int64_t N, CellResult* out) const {
  if (N > 0) solutions(centres[0]);
}

}  // namespace freeswing
