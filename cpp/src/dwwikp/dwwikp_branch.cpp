// The fixed-attitude-branch DWWIKP: one IK branch, continued from the start configuration over
// the grid (see dwwikp_branch.hpp for the method).
#include "freeswing/dwwikp/dwwikp_branch.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <sstream>

#include "freeswing/collision/collision_world.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/ik/ik.hpp"
#include "ik/ik_internal.hpp"
#include "dwwikp/locked_ik_cells.hpp"
#include "freeswing/trajectory/trajectory.hpp"
#include "freeswing/core/units.hpp"

namespace freeswing {

namespace {

// Distance between the centres of two neighbouring cells, in cells, by the squared index offset
// (1: a face, 2: an edge, 3: a corner neighbour). The step limit is a bound on the joint change
// per distance the end-effector travels (max_step per cell width), so a neighbour across an
// edge or a corner, √2 or √3 cells away, may differ by √2 or √3 times max_step.
constexpr double kCentreDistance[4] = {0.0, 1.0, 1.4142135623730951, 1.7320508075688772};

// Max-abs joint difference (rad), no wrapping: joints cannot pass their limits.
double joint_distance(const double* a, const double* b, int n) {
  double d = 0;
  for (int i = 0; i < n; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// The start configuration carried by Newton (steps of at most `lin` m and `ang` rad of attitude,
// each joint moving at most `joint` rad per step, like the path follower) from its own pose to
// (centre, attitude). False if it fails; q is then unspecified.
bool continue_to(const Robot& robot, int failed, Eigen::VectorXd& q, const Eigen::Vector3d& centre,
                 const Eigen::Matrix3d& R, double lin, double ang_step, double joint) {
  const Frame F0 = fk(robot, q.data());
  const Eigen::Quaterniond a(F0.R), b(R);
  const double ang = a.angularDistance(b);
  const int steps = std::max(1, static_cast<int>(std::ceil(
                                    std::max((centre - F0.p).norm() / lin, ang / ang_step))));
  for (int k = 1; k <= steps; ++k) {
    const double t = double(k) / steps;
    const Eigen::Vector3d p = F0.p + t * (centre - F0.p);
    const Eigen::Matrix3d Rk = a.slerp(t, b).toRotationMatrix();
    Eigen::VectorXd q1 = q;
    if (!track_pose(robot, failed, q1, p, Rk, 1e-10)) return false;
    if ((q1 - q).cwiseAbs().maxCoeff() > joint) return false;
    q = q1;
  }
  return true;
}

// True if Newton continuation from configuration `from` (at centre a) along the straight segment
// to centre b, in steps of at most `h`, ends at configuration `to` (the same solution): the two
// cells' solutions are on one branch along the segment, as the path follower would track it.
bool connected(const Robot& robot, int failed, const double* from, const double* to,
               const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Matrix3d& R,
               double h) {
  const int n = robot.n();
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(from, n);
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / h)));
  for (int k = 1; k <= steps; ++k)
    if (!track_pose(robot, failed, q, a + (double(k) / steps) * (b - a), R, 1e-10)) return false;
  return joint_distance(q.data(), to, n) < 1e-6;
}

// Newton continuation of the locked arm's free joints u (the reduced 6-chain) from the pose at
// centre a to centre b at attitude R: a predictor along the Jacobian, then a Newton corrector.
// The step is accepted when the corrector converges in ≤ 4 iterations close to the prediction
// (no jump to another branch) and inside the limits; otherwise it is halved (≤ kMaxHalvings
// times: a cell beyond a fold or a limit fails after at most 2^k small steps).
constexpr int kMaxHalvings = 3;
bool continue_chain(const ReducedChain& c, double* u, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b, const Eigen::Matrix3d& R, int depth = 0) {
  Eigen::Matrix<double, 6, 6> J;
  Frame F;
  chain_jacobian(c, u, J, F);
  Frame target;
  target.R = R;
  target.p = b;
  Eigen::Matrix<double, 6, 1> dx = ik::pose_error(target, F);
  Eigen::Matrix<double, 6, 1> du = J.partialPivLu().solve(dx);
  double v[6];
  bool ok = du.allFinite() && du.cwiseAbs().maxCoeff() < 0.35;
  if (ok) {
    for (int i = 0; i < 6; ++i) v[i] = u[i] + du(i);
    ok = false;
    for (int it = 0; it < 4 && !ok; ++it) {
      chain_jacobian(c, v, J, F);
      const Eigen::Matrix<double, 6, 1> e = ik::pose_error(target, F);
      if (e.head<3>().norm() < 1e-11 && e.tail<3>().norm() < 1e-11) {
        ok = true;
        break;
      }
      const Eigen::Matrix<double, 6, 1> d = J.partialPivLu().solve(e);
      if (!d.allFinite()) break;
      for (int i = 0; i < 6; ++i) v[i] += d(i);
    }
    if (ok) {
      double off = 0;
      for (int i = 0; i < 6; ++i) off = std::max(off, std::abs(v[i] - u[i] - du(i)));
      ok = off <= 0.3 * du.cwiseAbs().maxCoeff() + 1e-9;
      for (int i = 0; i < 6 && ok; ++i) ok = v[i] >= c.lower[i] && v[i] <= c.upper[i];
    }
  }
  if (ok) {
    std::copy(v, v + 6, u);
    return true;
  }
  if (depth >= kMaxHalvings) return false;
  const Eigen::Vector3d mid = 0.5 * (a + b);
  return continue_chain(c, u, a, mid, R, depth + 1) && continue_chain(c, u, mid, b, R, depth + 1);
}

}  // namespace

// The per-cell branch: every IK solution at every centre (batched IK), then breadth-first over
// the grid, each cell taking its solution nearest the neighbour's, checked by a Newton walk
// between the two centres. Fills m.count (solutions per centre), `on` and `BQ`.
template <class Neighbours>
void per_cell_branch(const Robot& robot, int failed, double locked_angle,
                     const Eigen::Matrix3d& attitude, const MapOptions& opt, DwwikpMap& m,
                     const Eigen::VectorXd& q0, Eigen::VectorXd qc, const Index3& si, double thr,
                     Neighbours&& for_neighbours, std::vector<char>& on, std::vector<double>& BQ) {
  auto fail = [&](const std::string& why) { m.infeasible = why; };  // a finding: m.infeasible says why
  const int n = robot.n();
  const GridSpec& g = m.grid;
  const std::int64_t C = g.size();
  const std::int64_t start = g.flat(si);
  // 1. Every solution at every centre, chunk by chunk: first[c], num[c] index the rows of Q.
  std::vector<std::int64_t> first(C, 0);
  std::vector<std::int32_t> num(C, 0);
  std::vector<double> Q;
  const double grid_bytes = C * map_bytes_per_cell(m.mode, n);
  {
    LockedCellSolver solver(robot, failed, locked_angle, attitude, opt.char_length, m.normalization, opt.ik);
    std::vector<Eigen::Vector3d> centres;
    IkBatch b;
    for (std::int64_t c0 = 0; c0 < C; c0 += opt.chunk) {
      const std::int64_t c1 = std::min(C, c0 + opt.chunk);
      centres.resize(c1 - c0);
      for (std::int64_t c = c0; c < c1; ++c) centres[c - c0] = g.center(g.unflat(c));
      solver.solve_all(centres.data(), c1 - c0, b);
      const double need = grid_bytes + double(Q.size() + b.q.size()) * sizeof(double);
      if (need > opt.memory_cap_bytes) {
        std::ostringstream e;
        e << "memory_cap: the branch map's IK solutions need more than " << need / (1 << 20)
          << " MiB (cap " << opt.memory_cap_bytes / (1 << 20) << " MiB); use a smaller box/cell";
        throw InputError(e.str());
      }
      const std::int64_t row0 = static_cast<std::int64_t>(Q.size()) / n;
      Q.insert(Q.end(), b.q.begin(), b.q.end());
      for (int s = 0; s < b.size(); ++s) {
        const std::int64_t c = c0 + b.index[s];
        if (num[c]++ == 0) first[c] = row0 + s;
      }
      if (opt.progress) opt.progress("map", 0.9 * double(c1) / C);
    }
  }
  for (std::int64_t c = 0; c < C; ++c) m.count[c] = num[c];
  auto row = [&](std::int64_t r) { return Q.data() + r * n; };
  // Which solutions collide (every row, in parallel): the branch does not enter such a cell.
  const std::int64_t rows = static_cast<std::int64_t>(Q.size()) / n;
  std::vector<std::uint8_t> hit(rows, 0);
  if (opt.collision && opt.collision->active()) {
#pragma omp parallel
    {
      CollisionQuery cq(*opt.collision);
#pragma omp for schedule(static)
      for (std::int64_t r = 0; r < rows; ++r) hit[r] = cq.collides(row(r));
    }
  }
  // The solution of cell c nearest ref (the first in solver order on a tie), and its distance.
  auto nearest = [&](std::int64_t c, const double* ref, double& dist) {
    std::int64_t best = -1;
    dist = INFINITY;
    for (std::int32_t k = 0; k < num[c]; ++k) {
      const double d = joint_distance(row(first[c] + k), ref, n);
      if (d < dist) dist = d, best = first[c] + k;
    }
    return best;
  };

  // 2. The start cell's solution.
  if (num[start] == 0) {
    std::ostringstream e;
    e << "branch_start: the centre of its end-effector's cell [" << g.center(si).transpose()
      << "] m has no IK solution with the map's attitude";
    return fail(e.str());
  }
  if (!m.branch.start_continued) qc = q0;  // fall back to the start configuration itself
  std::vector<std::int64_t> sol(C, -1);    // the branch solution's row, -1 = not on the branch
  double d0;
  sol[start] = nearest(start, qc.data(), d0);
  m.branch.start_distance = d0;
  // Continued: the same branch up to the IK's accuracy; not continued: within one step.
  if (d0 > (m.branch.start_continued ? 1e-6 : thr)) {
    std::ostringstream e;
    e << "branch_start: no IK solution at the centre of its cell [" << g.center(si).transpose()
      << "] m lies on its branch (nearest differs by " << d0 * kDegPerRad << " deg"
      << (m.branch.start_continued ? "" : "; the Newton continuation to the centre failed") << ")";
    return fail(e.str());
  }
  if (hit[sol[start]]) {
    Contact ct;
    CollisionQuery(*opt.collision).collides(row(sol[start]), &ct);
    std::ostringstream e;
    e << "branch_start: the configuration of its cell [" << g.center(si).transpose()
      << "] m collides (" << opt.collision->describe(ct) << ")";
    return fail(e.str());
  }

  // 3. Breadth-first continuation (serial, fixed neighbour order: deterministic).
  std::deque<std::int64_t> queue{start};
  while (!queue.empty()) {
    const std::int64_t p = queue.front();
    queue.pop_front();
    for_neighbours(p, [&](std::int64_t c, double cells) {
      if (sol[c] >= 0 || num[c] == 0) return;
      double d;
      const std::int64_t s = nearest(c, row(sol[p]), d);
      if (d >= thr * cells || !connected(robot, failed, row(sol[p]), row(s), g.center(g.unflat(p)),
                                 g.center(g.unflat(c)), attitude, 0.25 * g.cell)) {
        ++m.branch.rejected_steps;
        return;
      }
      if (hit[s]) {  // the branch would collide there
        if (!m.collision.empty()) m.collision[c] = 1;
        return;
      }
      bool agree = true;
      for_neighbours(c, [&](std::int64_t o, double cells_o) {
        if (agree && sol[o] >= 0 && joint_distance(row(s), row(sol[o]), n) >= thr * cells_o) agree = false;
      });
      if (!agree) {
        ++m.branch.rejected_seams;
        return;
      }
      sol[c] = s;
      queue.push_back(c);
    });
  }

  BQ.assign(static_cast<std::size_t>(C) * n, std::numeric_limits<double>::quiet_NaN());
  for (std::int64_t c = 0; c < C; ++c) {
    if (sol[c] < 0) continue;
    on[c] = 1;
    std::copy(row(sol[c]), row(sol[c]) + n, &BQ[c * n]);
  }
}

void fill_branch_map(const Robot& robot, int failed, double locked_angle,
                     const Eigen::Matrix3d& attitude, const MapOptions& opt, DwwikpMap& m) {
  auto fail = [&](const std::string& why) { m.infeasible = why; };  // a finding: m.infeasible says why
  const int n = robot.n();
  const GridSpec& g = m.grid;
  const std::int64_t C = g.size();
  const double reach = arm_reach(robot);
  const double thr = opt.branch_max_step > 0 ? opt.branch_max_step : default_branch_max_step(g.cell, reach);
  const double start_step = opt.branch_start_step > 0 ? opt.branch_start_step : default_branch_start_step(reach);
  m.branch = BranchInfo{};
  m.branch.max_step = thr;

  // Start cell (validated before the IK pass, so a bad start costs nothing).
  Eigen::VectorXd q0 = opt.branch_start;
  q0(failed) = locked_angle;
  const Frame F0 = fk(robot, q0.data());
  Index3 si;
  if (!g.locate(F0.p, si)) {
    std::ostringstream e;
    e << "branch_start: its end-effector [" << F0.p.transpose() << "] m lies outside the map box";
    return fail(e.str());
  }
  const std::int64_t start = g.flat(si);
  m.branch.start_cell = start;
  auto for_neighbours = [&](std::int64_t c, auto&& f) {
    const Index3 i = g.unflat(c);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (!dx && !dy && !dz) continue;
          const Index3 j{i[0] + dx, i[1] + dy, i[2] + dz};
          if (g.inside(j)) f(g.flat(j), kCentreDistance[dx * dx + dy * dy + dz * dz]);
        }
  };
  std::vector<double> BQ;  // the branch configuration of every cell (NaN = not on the branch)
  std::vector<char> on(C, 0);

  // Continuation (default): the start continued to its cell's centre, then breadth-first over
  // the grid, each cell's solution continued by Newton from the neighbour it is reached from.
  const ReducedChain rc = reduce_chain(robot, failed, locked_angle);
  double u0[6];
  for (int i = 0; i < 6; ++i) u0[i] = q0(rc.joint[i]);
  // The start cell holds the arm's own configuration at its exact end-effector position (not
  // its cell's centre, which the branch may not reach within the limits): the trajectory starts
  // there and flies straight to the next waypoint, so the neighbours are continued from F0.p.
  if (!opt.branch_per_cell) {
    m.branch.start_continued = true;
    const double need = C * (map_bytes_per_cell(m.mode, n) + (6.0 + n) * sizeof(double));
    if (need > opt.memory_cap_bytes) {
      std::ostringstream e;
      e << "memory_cap: the branch map needs more than " << need / (1 << 20) << " MiB (cap "
        << opt.memory_cap_bytes / (1 << 20) << " MiB); use a smaller box/cell";
      throw InputError(e.str());
    }
    std::vector<double> U(static_cast<std::size_t>(C) * 6, 0.0);
    std::copy(u0, u0 + 6, &U[start * 6]);
    // Collision of a continued solution u (the full configuration: u on the free joints).
    std::unique_ptr<CollisionQuery> cq;
    if (opt.collision && opt.collision->active()) cq = std::make_unique<CollisionQuery>(*opt.collision);
    Eigen::VectorXd qfull = q0;
    auto collides = [&](const double* u, Contact* ct = nullptr) {
      if (!cq) return false;
      for (int i = 0; i < 6; ++i) qfull(rc.joint[i]) = u[i];
      return cq->collides(qfull.data(), ct);
    };
    if (Contact ct; collides(u0, &ct)) {
      std::ostringstream e;
      e << "branch_start: the configuration of its cell [" << g.center(si).transpose()
        << "] m collides (" << opt.collision->describe(ct) << ")";
      return fail(e.str());
    }
    m.branch.start_distance = 0;
    m.branch.start_point = F0.p;
    on[start] = 1;
    std::deque<std::int64_t> queue{start};
    while (!queue.empty()) {
      const std::int64_t p = queue.front();
      queue.pop_front();
      for_neighbours(p, [&](std::int64_t c, double cells) {
        if (on[c]) return;
        double u[6];
        std::copy(&U[p * 6], &U[p * 6] + 6, u);
        const Eigen::Vector3d from = p == start ? F0.p : g.center(g.unflat(p));
        const Eigen::Vector3d to = g.center(g.unflat(c));
        const double dist = p == start ? std::max(cells, (to - from).norm() / g.cell) : cells;
        if (!continue_chain(rc, u, from, to, attitude) || joint_distance(u, &U[p * 6], 6) >= thr * dist) {
          ++m.branch.rejected_steps;
          return;
        }
        if (collides(u)) {  // the branch would collide there
          if (!m.collision.empty()) m.collision[c] = 1;
          return;
        }
        bool agree = true;
        for_neighbours(c, [&](std::int64_t o, double cells_o) {
          if (agree && on[o] && joint_distance(u, &U[o * 6], 6) >= thr * cells_o) agree = false;
        });
        if (!agree) {
          ++m.branch.rejected_seams;
          return;
        }
        std::copy(u, u + 6, &U[c * 6]);
        on[c] = 1;
        queue.push_back(c);
      });
    }
    BQ.assign(static_cast<std::size_t>(C) * n, std::numeric_limits<double>::quiet_NaN());
    for (std::int64_t c = 0; c < C; ++c) {
      m.count[c] = on[c];
      if (!on[c]) continue;
      BQ[c * n + failed] = locked_angle;
      for (int i = 0; i < 6; ++i) BQ[c * n + rc.joint[i]] = U[c * 6 + i];
    }
    if (opt.progress) opt.progress("map", 0.9);
  } else {
    m.branch.per_cell = true;
    Eigen::VectorXd qc = q0;
    m.branch.start_continued = continue_to(robot, failed, qc, g.center(si), attitude, start_step,
                                           opt.branch_start_attitude_step, opt.branch_start_joint_step);
    per_cell_branch(robot, failed, locked_angle, attitude, opt, m, q0, qc, si, thr,
                    for_neighbours, on, BQ);
    if (!m.infeasible.empty()) return;
  }

  if (!m.collision.empty())  // a cell reached later from another side is not a collision cell
    for (std::int64_t c = 0; c < C; ++c)
      if (on[c]) m.collision[c] = 0;

  // 4. Values: the IKPI and indices of each branch solution (per cell, in parallel).
  m.joints = n;
  m.branch_q.assign(static_cast<std::size_t>(C) * n, std::numeric_limits<float>::quiet_NaN());
  const JointMask mask = JointMask(1u) << failed;
#pragma omp parallel for schedule(static)
  for (std::int64_t c = 0; c < C; ++c) {
    if (!on[c]) continue;
    const double* q = &BQ[c * n];
    const DegradedIndices d = degraded_indices(robot, q, mask, opt.char_length);
    m.ikpi[c] = static_cast<float>(ikpi(d, m.normalization));
    m.manipulability[c] = static_cast<float>(d.manipulability);
    m.condition_number[c] = static_cast<float>(d.condition_number);
    m.min_singular_value[c] = static_cast<float>(d.min_singular_value);
    for (int i = 0; i < n; ++i) m.branch_q[c * n + i] = static_cast<float>(q[i]);
  }
  if (opt.progress) opt.progress("map", 1.0);
}

std::string branch_reaches(const Robot& robot, int failed, const DwwikpMap& m, const Eigen::Matrix3d& attitude,
                           const Eigen::Vector3d& p, Eigen::VectorXd* q_out) {
  const GridSpec& g = m.grid;
  const int n = robot.n();
  Index3 ci;
  if (m.mode != MapMode::FixedAttitudeBranch || m.joints != n || !g.locate(p, ci)) return "";
  const std::int64_t c = g.flat(ci);
  if (!std::isfinite(m.branch_q[c * n])) return "";
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q(i) = m.branch_q[c * n + i];
  const bool own = c == m.branch.start_cell && m.branch.start_point.allFinite();
  const Eigen::Vector3d a = own ? m.branch.start_point : g.center(ci);
  // The map keeps floats: refine at the point they were computed for (no motion, same branch).
  if (!track_pose(robot, failed, q, a, attitude, 1e-10))
    return "";  // not this check's concern: the map's own value is what the planner uses
  const double L = (p - a).norm();
  const double max_joint = 2.0 * kRadPerDeg, h0 = std::max(L / 4096, std::min(L, 0.25 * g.cell));
  double s = 0, h = h0;
  auto point = [](const Eigen::Vector3d& x) {
    std::ostringstream o;
    o.precision(4);
    o << "(" << x.x() << ", " << x.y() << ", " << x.z() << ") m";
    return o.str();
  };
  while (s < L - 1e-12) {
    const double s1 = std::min(L, s + h);
    Eigen::VectorXd q1 = q;
    const Eigen::Vector3d x = a + (L > 0 ? s1 / L : 0.0) * (p - a);
    const bool conv = track_pose(robot, failed, q1, x, attitude, 1e-10);
    if (conv && (q1 - q).cwiseAbs().maxCoeff() <= max_joint) {
      q = q1, s = s1, h = std::min(h0, 2 * h);
      continue;
    }
    if (h > h0 * 1e-4) {
      h *= 0.5;
      continue;
    }
    // Why: the pose is solved but a joint is past its limit, or Newton finds no nearby solution.
    std::ostringstream e;
    e.precision(4);
    const Frame F = fk(robot, q1.data());
    const bool solved = (F.p - x).norm() < 1e-8 && rotation_error(attitude, F.R).norm() < 1e-8;
    std::string past;
    for (int i = 0; i < n && solved; ++i) {
      const Joint& J = robot.joints()[i];
      if (within_limits(J, q1(i))) continue;
      std::ostringstream j;
      j.precision(4);
      j << (past.empty() ? "" : ", ") << "J" << i + 1 << " (" << J.name << ") would pass its "
        << (q1(i) < J.lower ? "lower" : "upper") << " limit " << (q1(i) < J.lower ? J.lower : J.upper) * kDegPerRad
        << " deg";
      past += j.str();
    }
    e << "continued on the arm's IK branch from " << (own ? "the arm's own position " : "its cell's centre ")
      << point(a) << ", " << s << " m of the " << L << " m to " << point(p) << ", ";
    if (!past.empty()) e << past;
    else if (conv) e << "a joint jumps (a singularity of the locked arm lies in between)";
    else e << "no IK solution near the branch (the branch folds back: the point is outside its reach)";
    return e.str();
  }
  if (q_out) *q_out = q;
  return "";
}

}  // namespace freeswing
