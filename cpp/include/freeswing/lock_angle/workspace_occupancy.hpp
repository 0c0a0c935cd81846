#pragma once
// Monte Carlo degraded workspaces of several candidate locked angles rasterized on ONE common
// grid (docs/method.md §3 steps 4–5): volume estimate = occupied cells · cell³.
//
// All candidates share the same random stream for the healthy joints (common random numbers):
// sample k of every candidate has the same healthy-joint angles, only the locked joint differs.
// That makes the volume differences between angles far less noisy than independent streams,
// which is what the argmax over angles needs. Samples are added incrementally (convergence
// studies continue the stream), and results are independent of the thread count.
#include <cstdint>
#include <vector>

#include "freeswing/core/grid.hpp"
#include "freeswing/core/robot.hpp"

namespace freeswing {

class WorkspaceOccupancy {
 public:
  WorkspaceOccupancy(const Robot& robot, int locked, std::vector<double> angles, GridSpec grid,
                     std::uint64_t seed, double memory_cap_bytes = 2e9);

  // The grid covering every candidate's workspace: bounding box of a pilot set of samples,
  // padded so that later samples fall inside (any that do not are counted in outside()).
  static GridSpec common_grid(const Robot& robot, int locked, const std::vector<double>& angles,
                              double cell, std::uint64_t seed, std::int64_t pilot = 20000);

  void add_samples(std::int64_t N);  // continues every candidate's stream by N samples
  std::int64_t samples() const { return samples_; }
  const GridSpec& grid() const { return grid_; }
  const std::vector<double>& angles() const { return angles_; }
  std::vector<std::int64_t> occupied() const;  // occupied cells per candidate
  std::vector<std::int64_t> outside() const { return outside_; }
  std::vector<std::uint8_t> cells(int candidate) const;  // 0/1 per cell, flat order

 private:
  const Robot& robot_;
  int locked_;
  std::vector<double> angles_;
  GridSpec grid_;
  std::uint64_t seed_;
  std::int64_t samples_ = 0;
  std::vector<std::vector<std::uint64_t>> marks_;  // one bit per cell (a grid fits in L1/L2)
  std::vector<std::int64_t> outside_;
  std::vector<std::int64_t> count_;
};

}  // namespace freeswing
