#pragma once
// The A* engine shared by the grid planners (`astar`, `astar-ikpi`): 26-connected moves between
// cell centres, step cost = step length + enter_cost(entered cell), only passable cells. Unless
// corner cutting is allowed, a diagonal move also needs every cell sharing the edge or corner it
// passes through (the other cells of the 2×2 or 2×2×2 block of the two cells) to be passable.
//
// Memory: 5 bytes per cell (float g, one byte = parent direction + closed bit) plus a binary heap
// of (float f, uint32 cell) with lazy deletion. The heap is capped at 11/8 entries per cell so the
// total stays ≤ 16 B/cell; at the cap, stale entries (closed cells, superseded f) are dropped,
// which leaves at most one entry per open cell.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "freeswing/core/error.hpp"
#include "freeswing/core/grid.hpp"
#include "freeswing/planning/planner.hpp"

namespace freeswing::detail {

struct AStarStats {
  std::int64_t expansions = 0;
  std::int64_t pushes = 0;
  std::size_t peak_heap_capacity = 0;
  double bytes_per_cell = 0;
};

struct Move {
  int dx, dy, dz;
  std::int64_t offset;
  float length;
  int n_side = 0;                 // cells beside a diagonal move (2 for an edge, 6 for a corner)
  std::int64_t side[6] = {0, 0, 0, 0, 0, 0};  // their offsets from the cell moved from
};

inline std::vector<Move> moves26(const GridSpec& g) {
  std::vector<Move> m;
  auto off = [&](int x, int y, int z) { return (x * g.shape[1] + y) * g.shape[2] + z; };
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        if (!dx && !dy && !dz) continue;
        Move mv{dx, dy, dz, off(dx, dy, dz),
                static_cast<float>(g.cell * std::sqrt(double(dx * dx + dy * dy + dz * dz)))};
        // The block spanned by the two cells: every corner (ex, ey, ez), e_a ∈ {0, d_a}.
        for (int ex = 0; ex <= std::abs(dx); ++ex)
          for (int ey = 0; ey <= std::abs(dy); ++ey)
            for (int ez = 0; ez <= std::abs(dz); ++ez) {
              const int n_off = ex + ey + ez;
              if (n_off == 0 || n_off == std::abs(dx) + std::abs(dy) + std::abs(dz)) continue;
              mv.side[mv.n_side++] = off(ex * dx, ey * dy, ez * dz);
            }
        m.push_back(mv);
      }
  return m;
}

// Search from cell s to cell t (both passable). passable(f) and enter_cost(f) (>= 0) take a flat
// index; h_step is an admissible lower bound on enter_cost per step (0 is always safe): the
// heuristic is Euclidean distance + h_step · (Chebyshev distance in cells), which is consistent.
// On success fills `cells` (s … t) and returns true; returns false when t is unreachable.
template <class Passable, class EnterCost>
bool grid_astar(const GridSpec& g, std::int64_t s, std::int64_t t, Passable passable,
                EnterCost enter_cost, float h_step, double memory_cap, std::vector<std::int64_t>& cells,
                AStarStats& st, bool corner_cutting = false) {
  const std::int64_t n = g.size();
  require(n < (std::int64_t(1) << 32), "map: more than 2^32 cells is not supported by the grid A*");
  g.check_memory(16.0, memory_cap, "map");
  const std::int64_t ny = g.shape[1], nz = g.shape[2];
  const auto mv = moves26(g);
  const Index3 ti = g.unflat(t);
  const float cell = static_cast<float>(g.cell);
  auto h = [&](std::int64_t ix, std::int64_t iy, std::int64_t iz) -> float {
    const float dx = float(ix - ti[0]), dy = float(iy - ti[1]), dz = float(iz - ti[2]);
    const float cheb = std::max({std::fabs(dx), std::fabs(dy), std::fabs(dz)});
    return cell * std::sqrt(dx * dx + dy * dy + dz * dz) + h_step * cheb;
  };
  constexpr std::uint8_t kClosed = 0x80, kNoParent = 0x1f;
  // g = -inf marks an impassable cell, so the neighbour loop reads one array: a move is taken only
  // if it improves g, which an impassable cell (-inf) or a closed one (final g, consistent h) never is.
  constexpr float kBlocked = -std::numeric_limits<float>::infinity();
  std::vector<float> gs(static_cast<std::size_t>(n));
  for (std::int64_t f = 0; f < n; ++f) gs[f] = passable(f) ? std::numeric_limits<float>::infinity() : kBlocked;
  std::vector<std::uint8_t> meta(static_cast<std::size_t>(n), kNoParent);

  struct Entry {
    float f;
    std::uint32_t idx;
  };
  auto cmp = [](const Entry& a, const Entry& b) { return a.f > b.f; };  // min-heap on f
  const std::size_t cap = std::max<std::size_t>(1024, static_cast<std::size_t>(n) * 11 / 8);
  std::vector<Entry> heap;
  heap.reserve(std::min<std::size_t>(cap, 4096));
  auto f_of = [&](std::uint32_t idx) {
    const std::int64_t ix = idx / (ny * nz), iy = (idx / nz) % ny, iz = idx % nz;
    return gs[idx] + h(ix, iy, iz);
  };
  auto push = [&](float f, std::uint32_t idx) {
    if (heap.size() == heap.capacity()) {
      if (heap.capacity() >= cap) {  // drop stale entries; at most one live entry per open cell
        heap.erase(std::remove_if(heap.begin(), heap.end(),
                                  [&](const Entry& e) {
                                    return (meta[e.idx] & kClosed) || e.f > f_of(e.idx);
                                  }),
                   heap.end());
        std::make_heap(heap.begin(), heap.end(), cmp);
      } else {
        heap.reserve(std::min(cap, 2 * heap.capacity()));
      }
    }
    heap.push_back({f, idx});
    std::push_heap(heap.begin(), heap.end(), cmp);
    ++st.pushes;
  };

  gs[s] = 0.f;
  {
    const Index3 si = g.unflat(s);
    push(h(si[0], si[1], si[2]), static_cast<std::uint32_t>(s));
  }
  bool found = false;
  while (!heap.empty()) {
    const Entry e = heap.front();
    std::pop_heap(heap.begin(), heap.end(), cmp);
    heap.pop_back();
    const std::uint32_t c = e.idx;
    if (meta[c] & kClosed) continue;
    const std::int64_t ix = c / (ny * nz), iy = (c / nz) % ny, iz = c % nz;
    if (e.f > gs[c] + h(ix, iy, iz)) continue;  // superseded entry
    meta[c] |= kClosed;
    ++st.expansions;
    if (c == t) {
      found = true;
      break;
    }
    const float gc = gs[c];
    const bool interior = ix > 0 && iy > 0 && iz > 0 && ix + 1 < g.shape[0] && iy + 1 < ny && iz + 1 < nz;
    for (std::size_t k = 0; k < mv.size(); ++k) {
      const Move& m = mv[k];
      const std::int64_t jx = ix + m.dx, jy = iy + m.dy, jz = iz + m.dz;
      if (!interior && (jx < 0 || jy < 0 || jz < 0 || jx >= g.shape[0] || jy >= ny || jz >= nz)) continue;
      const std::int64_t j = c + m.offset;
      const float gj = gs[j];
      const float base = gc + m.length;
      if (!(base < gj)) continue;
      if (!corner_cutting) {
        bool clear = true;
        for (int q = 0; q < m.n_side && clear; ++q) clear = gs[c + m.side[q]] != kBlocked;
        if (!clear) continue;
      }
      const float gn = base + enter_cost(j);
      if (gn < gj) {
        gs[j] = gn;
        meta[j] = static_cast<std::uint8_t>(k);
        push(gn + h(jx, jy, jz), static_cast<std::uint32_t>(j));
      }
    }
  }
  st.peak_heap_capacity = std::max(st.peak_heap_capacity, heap.capacity());
  st.bytes_per_cell = (5.0 * n + sizeof(Entry) * double(heap.capacity())) / double(n);
  cells.clear();
  if (!found) return false;
  for (std::int64_t c = t;;) {
    cells.push_back(c);
    if (c == s) break;
    c -= mv[meta[c] & 0x1f].offset;
  }
  std::reverse(cells.begin(), cells.end());
  return true;
}

// Waypoints of a cell path: the exact start point, the cell centres, the exact goal point
// (the start→centre and centre→goal legs stay inside their cells, so they add no crossings).
inline std::vector<Eigen::Vector3d> cell_path_waypoints(const GridSpec& g,
                                                        const std::vector<std::int64_t>& cells,
                                                        const Eigen::Vector3d& start,
                                                        const Eigen::Vector3d& goal) {
  std::vector<Eigen::Vector3d> w;
  w.push_back(start);
  if (cells.size() == 1) return {start, goal};  // one (convex, passable) cell: the straight line
  for (auto c : cells) {
    const Eigen::Vector3d p = g.center(g.unflat(c));
    if ((p - w.back()).norm() > 0) w.push_back(p);
  }
  if ((goal - w.back()).norm() > 0 || w.size() == 1) w.push_back(goal);
  return w;
}

// A grid planner's solve: A* from the start's cell to the goal's through the cells with U >= lo
// (step cost = step length + enter_cost(entered cell), in float, with grid_astar's h_step), then
// the waypoints and search_cost = Σ (step length + cost(entered cell)) in double, the objective
// the planner reports. `unreachable`: the status when the goal cell is not connected.
template <class EnterCost, class Cost>
PlannerOutput solve_on_grid(const PlanMap& m, const PlanRequest& q, float lo, EnterCost enter_cost, float h_step,
                            Cost cost, const char* unreachable) {
  const GridSpec& g = m.grid;
  Index3 si, ti;
  g.locate(q.start, si);
  g.locate(q.goal, ti);
  std::vector<std::int64_t> cells;
  AStarStats st;
  PlannerOutput out;
  out.found = grid_astar(
      g, g.flat(si), g.flat(ti), [&](std::int64_t f) { return m.u[f] >= lo; }, enter_cost, h_step, q.memory_cap,
      cells, st, q.corner_cutting);
  out.expansions = st.expansions;
  out.state_bytes_per_cell = st.bytes_per_cell;
  if (!out.found) {
    out.status = unreachable;
    return out;
  }
  out.status = "exact solution";
  out.waypoints = cell_path_waypoints(g, cells, q.start, q.goal);
  double c = 0;
  for (std::size_t k = 1; k < cells.size(); ++k)
    c += (g.center(g.unflat(cells[k])) - g.center(g.unflat(cells[k - 1]))).norm() + cost(cells[k]);
  out.search_cost = c;
  return out;
}

}  // namespace freeswing::detail
