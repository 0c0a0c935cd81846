#include "freeswing/dwwikp/dwwikp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/dwwikp/dwwikp_branch.hpp"
#include "freeswing/core/error.hpp"
#include "dwwikp/locked_ik_cells.hpp"
#include "freeswing/core/sampling.hpp"

namespace freeswing {

MapMode parse_map_mode(const std::string& s) {
  if (s == "monte-carlo") return MapMode::MonteCarlo;
  if (s == "fixed-attitude") return MapMode::FixedAttitude;
  if (s == "fixed-attitude-branch") return MapMode::FixedAttitudeBranch;
  throw InputError("mode: expected 'fixed-attitude', 'fixed-attitude-branch' or 'monte-carlo', got '" +
                   s + "'");
}

const char* map_mode_name(MapMode m) {
  switch (m) {
    case MapMode::MonteCarlo: return "monte-carlo";
    case MapMode::FixedAttitudeBranch: return "fixed-attitude-branch";
    default: return "fixed-attitude";
  }
}

double map_bytes_per_cell(MapMode mode, int joints) {
  // Branch mode: + the float configuration layer, and its search state (first row 8, count 4,
  // branch row 8).
  return kMapBytesPerCell + (mode == MapMode::FixedAttitudeBranch ? 4.0 * joints + 20 : 0.0);
}

std::int64_t DwwikpMap::reachable_cells() const {
  if (ikpi.empty() && reachable_as_read >= 0) return reachable_as_read;
  return std::count_if(ikpi.begin(), ikpi.end(), [](float u) { return !std::isnan(u); });
}

void snapped_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell,
                 Eigen::Vector3d& box_lo, Eigen::Vector3d& box_hi) {
  for (int a = 0; a < 3; ++a) {
    box_lo(a) = std::floor(lo(a) / cell) * cell;
    box_hi(a) = (std::floor(hi(a) / cell) + 1) * cell;  // hi itself lies inside the last cell
  }
}

namespace {

struct Sample {  // one Monte Carlo configuration's end-effector position and indices
  Eigen::Vector3d p;
  DegradedIndices d;
  bool collides = false;
};

struct Locked {
  JointMask mask;
  std::vector<double> q;  // locked angle at the failed joint, zero elsewhere
};

// indices = false: positions only (the default box when the ranges are given), no SVD.
// check_collisions: only the map pass needs to know (the range pass uses every sample).
void compute_samples(const Robot& robot, const Locked& L, const MapOptions& opt, std::int64_t first,
                     std::int64_t N, Sample* out, bool indices, bool check_collisions) {
  const CollisionWorld* cw = check_collisions && opt.collision && opt.collision->active() ? opt.collision : nullptr;
#pragma omp parallel
  {
    std::unique_ptr<CollisionQuery> cq = cw ? std::make_unique<CollisionQuery>(*cw) : nullptr;
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < N; ++k) {
      double q[kMaxJoints];
      sample_configuration(robot, L.mask, L.q.data(), opt.seed, first + k, q);
      const bool hit = cq ? cq->collides(q) : false;
      if (!indices) {
        out[k].p = fk(robot, q).p;
        out[k].collides = hit;
        continue;
      }
      JacobianMat J;
      Frame F;
      jacobian(robot, q, J, &F);
      out[k] = {F.p, degraded_indices(J, L.mask, opt.char_length), hit};
    }
  }
}

void report(const MapOptions& opt, const char* stage, double f) {
  if (opt.progress) opt.progress(stage, f);
}

void allocate(DwwikpMap& m) {
  const std::size_t c = m.grid.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  m.ikpi.assign(c, nan);
  m.count.assign(c, 0);
  m.manipulability.assign(c, nan);
  m.condition_number.assign(c, nan);
  m.min_singular_value.assign(c, nan);
}

// Folds samples [first, first + N) (already computed in s) into the map, in sample order.
void reduce_samples(DwwikpMap& m, const Sample* s, std::int64_t N, std::vector<double>& u,
                    std::vector<std::int64_t>& cell) {
  u.resize(N);
  cell.resize(N);
#pragma omp parallel for schedule(static)
  for (std::int64_t k = 0; k < N; ++k) {
    u[k] = ikpi(s[k].d, m.normalization);
    Index3 i;
    cell[k] = m.grid.locate(s[k].p, i) ? m.grid.flat(i) : -1;
  }
  for (std::int64_t k = 0; k < N; ++k) {  // serial: the first sample wins a tie
    const std::int64_t c = cell[k];
    if (c < 0) continue;
    if (s[k].collides) {  // dropped: the arm cannot be there
      ++m.collision[c];
      continue;
    }
    ++m.count[c];
    const float uf = static_cast<float>(u[k]);
    if (std::isnan(m.ikpi[c]) || uf < m.ikpi[c]) {
      m.ikpi[c] = uf;
      m.manipulability[c] = static_cast<float>(s[k].d.manipulability);
      m.condition_number[c] = static_cast<float>(s[k].d.condition_number);
      m.min_singular_value[c] = static_cast<float>(s[k].d.min_singular_value);
    }
  }
}

void check_options(const Robot& robot, int failed, double locked_angle,
                   const Eigen::Matrix3d& R, const MapOptions& opt) {
  require(failed >= 0 && failed < robot.n(), "failed_joint: out of range");
  const Joint& j = robot.joints()[failed];
  require(std::isfinite(locked_angle), "locked_angle: must be finite (rad)");
  require(within_limits(j, locked_angle), "locked_angle: outside " + j.name + "'s limits");
  require(opt.samples >= 0 && opt.samples < (std::int64_t(1) << 31),
          "samples: must be in [0, 2^31)");
  require(std::isfinite(opt.cell) && opt.cell > 0, "cell: must be a positive length (m)");
  require(std::isfinite(opt.char_length) && opt.char_length >= 0,
          "characteristic_length: must be a finite length >= 0");
  require(opt.memory_cap_bytes > 0, "memory_cap: must be > 0");
  require(opt.chunk >= 1, "chunk: must be >= 1");
  if (opt.has_ranges) opt.ranges.validate();
  if (opt.mode == MapMode::MonteCarlo) require(opt.samples >= 1, "samples: monte-carlo needs >= 1");
  if (!opt.has_ranges || !opt.has_box)
    require(opt.samples >= 2,
            "samples: need >= 2 Monte Carlo samples for the index ranges and the default box "
            "(or give both ranges and box)");
  if (opt.mode != MapMode::MonteCarlo) {
    require(R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                R.determinant() > 0,
            "pose: the attitude must be a rotation matrix");
  }
  if (opt.mode == MapMode::FixedAttitudeBranch) {
    require(opt.branch_start.size() == robot.n(),
            "branch_start: fixed-attitude-branch needs the start configuration (" +
                std::to_string(robot.n()) + " angles, rad)");
    robot.check_q(opt.branch_start, "branch_start");
    require(std::abs(opt.branch_start(failed) - locked_angle) <= 1e-6,
            "branch_start: its " + j.name + " must be the locked angle (within 1e-6 rad)");
    require(std::isfinite(opt.branch_max_step) && opt.branch_max_step >= 0,
            "branch_max_step: must be >= 0 rad (0 = default)");
    require(std::isfinite(opt.branch_start_step) && opt.branch_start_step >= 0,
            "branch_start_step: must be >= 0 m (0 = default)");
    require(std::isfinite(opt.branch_start_attitude_step) && opt.branch_start_attitude_step > 0,
            "branch_start_attitude_step: must be > 0 rad");
    require(std::isfinite(opt.branch_start_joint_step) && opt.branch_start_joint_step > 0,
            "branch_start_joint_step: must be > 0 rad");
  }
}

}  // namespace

DwwikpMap build_dwwikp(const Robot& robot, int failed, double locked_angle,
                       const Eigen::Matrix3d& attitude, const MapOptions& options) {
  MapOptions opt = options;
  require(std::isfinite(opt.cell) && opt.cell >= 0, "cell: must be a positive length (m), or 0 for the default");
  if (opt.cell == 0) opt.cell = default_cell(arm_reach(robot));
  check_options(robot, failed, locked_angle, attitude, opt);
  Locked L{JointMask(1u) << failed, std::vector<double>(robot.n(), 0.0)};
  L.q[failed] = locked_angle;

  DwwikpMap m;
  m.mode = opt.mode;
  m.samples = opt.samples;
  if (opt.has_box) {
    m.grid = GridSpec::covering(opt.box_lo, opt.box_hi, opt.cell);
    m.grid.check_memory(map_bytes_per_cell(opt.mode, robot.n()), opt.memory_cap_bytes, "box/cell");
  }

  // Pass 1: the samples' index ranges and bounding box (kept for pass 2 if they fit).
  const bool need_pass1 = !opt.has_ranges || !opt.has_box;
  const bool mc = opt.mode == MapMode::MonteCarlo;
  std::vector<Sample> kept;
  if (need_pass1) {
    const double buf = double(opt.samples) * sizeof(Sample);
    const double grid_bytes = opt.has_box ? m.grid.size() * map_bytes_per_cell(opt.mode, robot.n()) : 0.0;
    const bool keep = mc && buf <= opt.sample_buffer_cap_bytes &&
                      buf + grid_bytes <= opt.memory_cap_bytes && buf <= 0.5 * opt.memory_cap_bytes;
    std::vector<Sample> chunk;
    if (keep) kept.resize(opt.samples);
    else chunk.resize(std::min(opt.chunk, opt.samples));
    IndexRangeAccumulator acc;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (std::int64_t first = 0; first < opt.samples; first += opt.chunk) {
      const std::int64_t N = std::min(opt.chunk, opt.samples - first);
      Sample* s = keep ? kept.data() + first : chunk.data();
      const bool indices = !opt.has_ranges || mc;  // else only the box is needed
      compute_samples(robot, L, opt, first, N, s, indices, keep);  // kept samples serve the map pass too
      for (std::int64_t k = 0; k < N; ++k) {  // serial and exact: order-independent anyway
        if (indices) acc.add(s[k].d);
        lo = lo.cwiseMin(s[k].p);
        hi = hi.cwiseMax(s[k].p);
      }
      report(opt, "sampling", double(first + N) / opt.samples);
    }
    m.sample_lo = lo;
    m.sample_hi = hi;
    m.normalization = opt.has_ranges ? opt.ranges : acc.normalization(opt.kappa_scale);
    if (!opt.has_box) {
      Eigen::Vector3d blo, bhi;
      snapped_box(lo, hi, opt.cell, blo, bhi);
      m.grid = GridSpec::covering(blo, bhi, opt.cell);
      const double cap = opt.memory_cap_bytes - kept.size() * sizeof(Sample);
      const double per_cell = map_bytes_per_cell(opt.mode, robot.n());
      if (m.grid.size() * per_cell > cap) std::vector<Sample>().swap(kept);  // recompute
      m.grid.check_memory(per_cell, opt.memory_cap_bytes, "box/cell");
    }
  } else {
    m.normalization = opt.ranges;
  }
  allocate(m);
  if (opt.collision && opt.collision->active()) m.collision.assign(m.grid.size(), 0);

  // Pass 2: the map.
  if (mc) {
    std::vector<double> u;
    std::vector<std::int64_t> cell;
    std::vector<Sample> chunk(kept.empty() ? std::min(opt.chunk, opt.samples) : 0);
    for (std::int64_t first = 0; first < opt.samples; first += opt.chunk) {
      const std::int64_t N = std::min(opt.chunk, opt.samples - first);
      const Sample* s = kept.empty() ? chunk.data() : kept.data() + first;
      if (kept.empty()) compute_samples(robot, L, opt, first, N, chunk.data(), true, true);
      reduce_samples(m, s, N, u, cell);
      report(opt, "map", double(first + N) / opt.samples);
    }
  } else if (opt.mode == MapMode::FixedAttitudeBranch) {
    fill_branch_map(robot, failed, locked_angle, attitude, opt, m);
  } else {
    LockedCellSolver solver(robot, failed, locked_angle, attitude, opt.char_length, m.normalization, opt.ik);
    const std::int64_t C = m.grid.size();
    std::vector<Eigen::Vector3d> centres;
    std::vector<CellResult> res;
    for (std::int64_t c0 = 0; c0 < C; c0 += opt.chunk) {
      const std::int64_t c1 = std::min(C, c0 + opt.chunk);
      centres.resize(c1 - c0);
      res.assign(c1 - c0, CellResult{});
      for (std::int64_t c = c0; c < c1; ++c) centres[c - c0] = m.grid.center(m.grid.unflat(c));
      solver.solve(centres.data(), c1 - c0, res.data(), opt.collision);
      for (std::int64_t c = c0; c < c1; ++c) {
        const CellResult& r = res[c - c0];
        m.count[c] = r.solutions;
        m.continuum_cells += r.continuum;
        if (!m.collision.empty()) m.collision[c] = r.colliding;
        if (r.solutions > r.colliding) {
          m.ikpi[c] = static_cast<float>(r.ikpi);
          m.manipulability[c] = static_cast<float>(r.indices.manipulability);
          m.condition_number[c] = static_cast<float>(r.indices.condition_number);
          m.min_singular_value[c] = static_cast<float>(r.indices.min_singular_value);
        }
      }
      report(opt, "map", double(c1) / C);
    }
  }
  return m;
}

}  // namespace freeswing
