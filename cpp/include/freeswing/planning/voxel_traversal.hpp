#pragma once
// Voxel traversal of a straight segment, in two geometries:
//
//  * conservative (the default): every cell whose CLOSED box meets the segment, in order. Where
//    the segment passes exactly through a face, an edge or a corner of cells (a 26-connected
//    diagonal move between cell centres, a segment running along a cell face), every cell that
//    shares that face/edge/corner is visited too, with a zero-length interval t0 == t1 when the
//    segment only touches it. A robot following the segment passes there, so those cells must be
//    safe as well (docs/planning.md, "Conservative geometry").
//  * corner cutting (the paper's): Amanatides & Woo (1987), only the cells whose interior the
//    segment crosses; at an edge or a corner (within kTieEps in t) all crossing axes step at once,
//    so the cells that only touch the segment there are not visited.
//
// Both visit, in order, each cell with the parameter interval [t0, t1] ⊂ [0, 1] spent in it.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "freeswing/core/grid.hpp"

namespace freeswing {

constexpr double kTieEps = 1e-9;     // in units of the segment parameter t
constexpr double kOnFaceEps = 1e-9;  // in cell units: a coordinate this close to a face is on it

enum class Traversal {
  Conservative,   // every cell the closed segment touches (default)
  CornerCutting,  // only cells whose interior it crosses (the paper's)
};

inline Traversal traversal_for(bool corner_cutting) {
  return corner_cutting ? Traversal::CornerCutting : Traversal::Conservative;
}

// visit(const Index3& cell, std::int64_t flat, double t0, double t1) -> bool (false = stop).
// Returns false if an endpoint lies outside the closed grid box or the visitor stopped early.
template <class Visit>
bool traverse_segment_crossing(const GridSpec& g, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                               Visit&& visit) {
  Eigen::Vector3d u0 = (p0 - g.origin) / g.cell, u1 = (p1 - g.origin) / g.cell;
  Index3 i;
  int step[3];
  double t_max[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    const double n = static_cast<double>(g.shape[a]);
    const double tol = 1e-9 * std::max(1.0, n);
    if (!(u0(a) >= -tol && u0(a) <= n + tol && u1(a) >= -tol && u1(a) <= n + tol)) return false;
    i[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(u0(a))), 0, g.shape[a] - 1);
    const double d = u1(a) - u0(a);
    if (d > 0) {
      step[a] = 1;
      t_max[a] = (static_cast<double>(i[a] + 1) - u0(a)) / d;
      t_delta[a] = 1.0 / d;
    } else if (d < 0) {
      step[a] = -1;
      t_max[a] = (static_cast<double>(i[a]) - u0(a)) / d;
      t_delta[a] = -1.0 / d;
    } else {
      step[a] = 0;
      t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  double t = 0.0;
  for (;;) {
    const double t_next = std::min({t_max[0], t_max[1], t_max[2]});
    if (t_next >= 1.0 - kTieEps) return visit(static_cast<const Index3&>(i), g.flat(i), t, 1.0);
    if (!visit(static_cast<const Index3&>(i), g.flat(i), t, t_next)) return false;
    for (int a = 0; a < 3; ++a) {
      if (t_max[a] <= t_next + kTieEps) {
        i[a] += step[a];
        t_max[a] += t_delta[a];
      }
    }
    if (!g.inside(i)) return true;  // left the box by rounding at the far end: done
    t = t_next;
  }
}

namespace detail {

// Up to two indices along one axis (a coordinate on a face touches the cells on both sides).
struct AxisCells {
  std::int64_t v[2];
  int n = 0;
  void add(std::int64_t x, std::int64_t size) {
    if (x < 0 || x >= size) return;
    if (n && v[n - 1] == x) return;
    v[n++] = x;
  }
};

// Nearest integer r when u lies within kOnFaceEps of it (u is on a face), else no.
inline bool on_face(double u, std::int64_t& r) {
  const double k = std::round(u);
  if (std::abs(u - k) >= kOnFaceEps) return false;
  r = static_cast<std::int64_t>(k);
  return true;
}

}  // namespace detail

// Conservative traversal: see the header comment.
template <class Visit>
bool traverse_segment_touching(const GridSpec& g, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                               Visit&& visit) {
  using detail::AxisCells;
  const Eigen::Vector3d u0 = (p0 - g.origin) / g.cell, u1 = (p1 - g.origin) / g.cell;
  bool moving[3];
  int step[3] = {0, 0, 0};
  Index3 i{0, 0, 0};                // current cell along the moving axes
  AxisCells fixed[3];               // the index set of each fixed axis
  double t_max[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    const std::int64_t size = g.shape[a];
    const double n = static_cast<double>(size);
    const double tol = 1e-9 * std::max(1.0, n);
    if (!(u0(a) >= -tol && u0(a) <= n + tol && u1(a) >= -tol && u1(a) <= n + tol)) return false;
    const double d = u1(a) - u0(a);
    // An axis that moves less than the face tolerance is fixed (both endpoints on one face,
    // up to rounding).
    moving[a] = std::abs(d) >= kOnFaceEps;
    t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
    std::int64_t r;
    if (!moving[a]) {
      const double c = 0.5 * (u0(a) + u1(a));
      if (detail::on_face(c, r)) {
        fixed[a].add(r - 1, size);
        fixed[a].add(r, size);
      } else {
        fixed[a].add(std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(c)), 0, size - 1), size);
      }
      continue;
    }
    step[a] = d > 0 ? 1 : -1;
    if (detail::on_face(u0(a), r))
      i[a] = d > 0 ? r : r - 1;  // starting on a face: the first cell is the one ahead
    else
      i[a] = static_cast<std::int64_t>(std::floor(u0(a)));
    i[a] = std::clamp<std::int64_t>(i[a], 0, size - 1);
    const double next_face = static_cast<double>(d > 0 ? i[a] + 1 : i[a]);
    t_max[a] = (next_face - u0(a)) / d;
    t_delta[a] = 1.0 / std::abs(d);
  }
  // The cells of an interval: the current index on moving axes, the fixed sets elsewhere.
  auto interval_axis = [&](int a, const Index3& at) {
    AxisCells s;
    if (moving[a]) s.add(at[a], g.shape[a]);
    else s = fixed[a];
    return s;
  };
  // Visit every cell of the product of per-axis sets that is in neither `before` nor `after`
  // (the moving-axis indices of the neighbouring intervals; null = none), with [t, t].
  auto visit_point = [&](const AxisCells* sets, const Index3* before, const Index3* after, double t) {
    for (int x = 0; x < sets[0].n; ++x)
      for (int y = 0; y < sets[1].n; ++y)
        for (int z = 0; z < sets[2].n; ++z) {
          const Index3 c{sets[0].v[x], sets[1].v[y], sets[2].v[z]};
          auto same = [&](const Index3* iv) {
            if (!iv) return false;
            for (int a = 0; a < 3; ++a)
              if (moving[a] && c[a] != (*iv)[a]) return false;
            return true;
          };
          if (same(before) || same(after)) continue;
          if (!visit(c, g.flat(c), t, t)) return false;
        }
    return true;
  };
  auto visit_interval = [&](const Index3& at, double t0, double t1) {
    const AxisCells s[3] = {interval_axis(0, at), interval_axis(1, at), interval_axis(2, at)};
    for (int x = 0; x < s[0].n; ++x)
      for (int y = 0; y < s[1].n; ++y)
        for (int z = 0; z < s[2].n; ++z) {
          const Index3 c{s[0].v[x], s[1].v[y], s[2].v[z]};
          if (!visit(c, g.flat(c), t0, t1)) return false;
        }
    return true;
  };

  // The cells an endpoint u touches, per axis, with i the cell of the interval it ends: on a face
  // of a moving axis also the cell on the face's other side.
  auto endpoint_axes = [&](const Eigen::Vector3d& u, AxisCells* s) {
    for (int a = 0; a < 3; ++a) {
      std::int64_t r;
      if (!moving[a]) s[a] = fixed[a];
      else if (detail::on_face(u(a), r)) s[a].add(r - 1, g.shape[a]), s[a].add(r, g.shape[a]);
      else s[a].add(i[a], g.shape[a]);
    }
  };
  // The start point: on a face of a moving axis it also touches the cell behind.
  {
    AxisCells s[3];
    endpoint_axes(u0, s);
    if (!visit_point(s, nullptr, &i, 0.0)) return false;
  }
  double t = 0.0;
  for (;;) {
    const double t_next = std::min({t_max[0], t_max[1], t_max[2]});
    if (t_next >= 1.0 - kTieEps) {
      if (!visit_interval(i, t, 1.0)) return false;
      // The end point: on a face of a moving axis it also touches the cell ahead.
      AxisCells s[3];
      endpoint_axes(u1, s);
      return visit_point(s, &i, nullptr, 1.0);
    }
    if (!visit_interval(i, t, t_next)) return false;
    // The crossing point: axes crossing here contribute the cells on both sides.
    const Index3 before = i;
    AxisCells s[3];
    for (int a = 0; a < 3; ++a) {
      if (!moving[a]) {
        s[a] = fixed[a];
        continue;
      }
      s[a].add(i[a], g.shape[a]);
      if (t_max[a] <= t_next + kTieEps) {
        i[a] += step[a];
        t_max[a] += t_delta[a];
        s[a].add(i[a], g.shape[a]);
      }
    }
    const bool in = g.inside(i);
    if (!visit_point(s, &before, in ? &i : nullptr, t_next)) return false;
    if (!in) return true;  // left the box by rounding at the far end: done
    t = t_next;
  }
}

template <class Visit>
bool traverse_segment(const GridSpec& g, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                      Traversal mode, Visit&& visit) {
  if (mode == Traversal::CornerCutting) return traverse_segment_crossing(g, p0, p1, visit);
  return traverse_segment_touching(g, p0, p1, visit);
}

// True if every cell the segment traverses (in `mode`) has value >= lo (NaN never passes).
inline bool segment_passable(const GridSpec& g, const float* u, float lo, const Eigen::Vector3d& p0,
                             const Eigen::Vector3d& p1, Traversal mode = Traversal::Conservative) {
  return traverse_segment(g, p0, p1, mode, [&](const Index3&, std::int64_t f, double, double) {
    return u[f] >= lo;
  });
}

}  // namespace freeswing
