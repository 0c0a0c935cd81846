#include "freeswing/trajectory/time_optimal.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "freeswing/core/error.hpp"

namespace freeswing {

namespace {

// The feasible set of one grid point's two-variable problem, as bounds on u linear in x:
// lower_k(x) = α_k + β_k x ≤ u ≤ γ_k + δ_k x = upper_k(x), and xl ≤ x ≤ xh.
struct PointProblem {
  std::vector<double> al, be, ga, de;
  double xl = 0, xh = INFINITY;
  bool empty = false;

  void reset(double x_max) {
    al.clear(), be.clear(), ga.clear(), de.clear();
    xl = 0, xh = x_max, empty = false;
  }
  // lo ≤ a u + b x ≤ hi
  void add(double a, double b, double lo, double hi) {
    if (std::abs(a) > 1e-9 * std::abs(b) && a != 0) {
      const double ia = 1.0 / a;
      double l0 = lo * ia, h0 = hi * ia, sl = -b * ia;
      if (a < 0) std::swap(l0, h0);
      if (std::isfinite(l0)) al.push_back(l0), be.push_back(sl);
      if (std::isfinite(h0)) ga.push_back(h0), de.push_back(sl);
    } else if (b > 0) {  // a bound on x alone (the row does not depend on s̈)
      xh = std::min(xh, hi / b), xl = std::max(xl, lo / b);
    } else if (b < 0) {
      xh = std::min(xh, lo / b), xl = std::max(xl, hi / b);
    } else if (lo > 0 || hi < 0) {
      empty = true;  // 0 ∉ [lo, hi] at any speed (gravity above a torque limit)
    }
  }
  // max lower and min upper at x; slopes of the active lines, ties broken toward the one-sided
  // derivative in the direction of travel (dir < 0: leftward, > 0: rightward).
  void eval(double x, int dir, double& L, double& sL, double& U, double& sU) const {
    L = -INFINITY, sL = 0, U = INFINITY, sU = 0;
    for (size_t k = 0; k < al.size(); ++k) L = std::max(L, al[k] + be[k] * x);
    for (size_t k = 0; k < ga.size(); ++k) U = std::min(U, ga[k] + de[k] * x);
    const double tl = 1e-13 * (1 + std::abs(L)), tu = 1e-13 * (1 + std::abs(U));
    bool first = true;
    for (size_t k = 0; k < al.size(); ++k)
      if (al[k] + be[k] * x >= L - tl) sL = first ? be[k] : (dir < 0 ? std::min(sL, be[k]) : std::max(sL, be[k])), first = false;
    first = true;
    for (size_t k = 0; k < ga.size(); ++k)
      if (ga[k] + de[k] * x <= U + tu) sU = first ? de[k] : (dir < 0 ? std::max(sU, de[k]) : std::min(sU, de[k])), first = false;
  }
  // The largest (dir < 0: start at xh, move left) or smallest (dir > 0) feasible x: Newton on
  // the convex f(x) = max lower − min upper, exact on a piecewise-linear f (it never passes the
  // root: f lies above its tangent lines). false: empty.
  bool extreme(int dir, double& x) const {
    if (empty || !(xl <= xh)) return false;
    x = dir < 0 ? xh : xl;
    if (!std::isfinite(x)) return false;
    for (int it = 0; it < 200; ++it) {
      double L, sL, U, sU;
      eval(x, dir, L, sL, U, sU);
      const double F = L - U;
      if (F <= 1e-12 * (1 + std::abs(L) + std::abs(U))) return true;
      const double g = sL - sU;
      if (dir < 0 ? g <= 0 : g >= 0) return false;  // f grows the way we go: no feasible x
      const double xn = x - F / g;
      if (dir < 0 ? xn < xl : xn > xh) return false;
      if (xn == x) return true;
      x = xn;
    }
    return true;
  }
};

}  // namespace

PathLimits joint_path_limits(const std::vector<double>& s, const Eigen::MatrixXd& q, const Eigen::MatrixXd& dq,
                             const Eigen::MatrixXd& ddq, const MotionLimits& lim, int locked,
                             LockedArm* torque_arm, double scale) {
  const int n = static_cast<int>(q.rows());
  const Eigen::Index N = static_cast<Eigen::Index>(s.size());
  require(q.cols() == N && dq.cols() == N && ddq.cols() == N && lim.n() == n, "joint_path_limits: sizes");
  PathLimits P;
  P.s = s;
  P.x_max.assign(s.size(), INFINITY);
  std::vector<int> torque_rows;
  if (torque_arm)
    for (int c = 0; c < torque_arm->dof(); ++c)
      if (lim.has_torque(torque_arm->free_joints()[c])) torque_rows.push_back(c);
  P.rows = (n - 1) + static_cast<int>(torque_rows.size());
  P.a.resize(P.rows, N), P.b.resize(P.rows, N), P.lo.resize(P.rows, N), P.hi.resize(P.rows, N);
  const int d = torque_arm ? torque_arm->dof() : 0;
  MatJ M;
  VecJ h, g, qf(d), dqf(d), ddqf(d);
  for (Eigen::Index i = 0; i < N; ++i) {
    int r = 0;
    for (int j = 0; j < n; ++j) {
      if (j == locked) continue;
      const double v = scale * lim.velocity(j), a = scale * lim.acceleration(j);
      if (dq(j, i) != 0) P.x_max[i] = std::min(P.x_max[i], (v / dq(j, i)) * (v / dq(j, i)));
      P.a(r, i) = dq(j, i), P.b(r, i) = ddq(j, i), P.lo(r, i) = -a, P.hi(r, i) = a;
      ++r;
    }
    if (torque_rows.empty()) continue;
    for (int c = 0; c < d; ++c) {
      const int j = torque_arm->free_joints()[c];
      qf(c) = q(j, i), dqf(c) = dq(j, i), ddqf(c) = ddq(j, i);
    }
    // τ(ṡ, s̈) = M q' s̈ + (M q'' + h(q, q')) ṡ² + g: h is quadratic in the joint rates.
    torque_arm->evaluate(qf.data(), dqf.data(), M, h, g);
    const VecJ ta = M * dqf, tb = M * ddqf + h;
    for (int c : torque_rows) {
      const double tmax = scale * lim.torque(torque_arm->free_joints()[c]);
      P.a(r, i) = ta(c), P.b(r, i) = tb(c), P.lo(r, i) = -tmax - g(c), P.hi(r, i) = tmax - g(c);
      ++r;
    }
  }
  return P;
}

TimeLaw time_optimal_law(const PathLimits& P) {
  TimeLaw L;
  const size_t N1 = P.s.size();
  require(N1 >= 3, "time_optimal_law: need at least 3 grid points");
  const size_t N = N1 - 1;
  std::vector<double> Klo(N1, 0.0), Khi(N1, 0.0);
  PointProblem pp;
  pp.al.reserve(2 * P.rows + 1), pp.be.reserve(2 * P.rows + 1), pp.ga.reserve(2 * P.rows + 1), pp.de.reserve(2 * P.rows + 1);
  // Point i's rows, and point i+1's in the interval's unknowns (x_{i+1} = x_i + 2 Δ_i u_i): the
  // first-order interpolation scheme of Pham & Pham (§VI-A). Collocation at s_i alone lets u_i
  // break a limit at s_{i+1} wherever |q'| grows fast along the path (near a singularity:
  // +22 % on bupt_j1's far goal at ds = 1 cm).
  auto load = [&](size_t i) {
    pp.reset(P.x_max[i]);
    for (int r = 0; r < P.rows; ++r) pp.add(P.a(r, i), P.b(r, i), P.lo(r, i), P.hi(r, i));
    if (i + 1 >= N1) return;
    const double D2 = 2 * (P.s[i + 1] - P.s[i]);
    for (int r = 0; r < P.rows; ++r)
      pp.add(P.a(r, i + 1) + D2 * P.b(r, i + 1), P.b(r, i + 1), P.lo(r, i + 1), P.hi(r, i + 1));
  };
  auto fail = [&](size_t i, const char* why) {
    std::ostringstream m;
    m << "trajectory: the time law has no feasible speed at s = " << P.s[i] << " (" << why << ")";
    L.message = m.str();
    return L;
  };
  // Backward: K_N = {0} (at rest at the end); K_i = the x_i with an admissible u_i that lands in K_{i+1}.
  for (size_t i = N; i-- > 0;) {
    const double D = P.s[i + 1] - P.s[i];
    load(i);
    pp.add(2 * D, 1.0, Klo[i + 1], Khi[i + 1]);
    double lo, hi;
    if (!pp.extreme(+1, lo) || !pp.extreme(-1, hi)) return fail(i, "no admissible acceleration within the limits");
    Klo[i] = lo, Khi[i] = std::max(lo, hi);
  }
  if (Klo[0] > 1e-12 * (1 + Khi[0])) return fail(0, "cannot start from rest");
  // Forward: the largest admissible s̈ that stays in the controllable set of the next point.
  L.s = P.s;
  L.x.assign(N1, 0.0);
  L.u.assign(N, 0.0);
  L.t.assign(N1, 0.0);
  for (size_t i = 0; i < N; ++i) {
    const double D = P.s[i + 1] - P.s[i], x = L.x[i];
    load(i);
    pp.add(2 * D, 1.0, Klo[i + 1], Khi[i + 1]);
    double Lo, sL, Up, sU;
    pp.eval(x, -1, Lo, sL, Up, sU);
    double u = std::isfinite(Up) ? Up : (Khi[i + 1] - x) / (2 * D);
    double xn = std::clamp(x + 2 * D * u, Klo[i + 1], Khi[i + 1]);
    if (i + 1 == N) xn = 0;
    L.x[i + 1] = std::max(0.0, xn);
    L.u[i] = (L.x[i + 1] - x) / (2 * D);  // consistent with the clamped x
    const double vs = std::sqrt(x) + std::sqrt(L.x[i + 1]);
    if (!(vs > 0)) return fail(i, "the law stops between two grid points");
    L.t[i + 1] = L.t[i] + 2 * D / vs;
  }
  L.duration = L.t.back();
  L.ok = true;
  return L;
}

void TimeLaw::at(double tq, double& sv, double& sd, double& sdd, size_t* hint) const {
  const size_t N = u.size();
  tq = std::clamp(tq, 0.0, duration);
  size_t i = hint ? std::min(*hint, N - 1) : 0;
  if (t[i] > tq) i = 0;
  if (!hint || t[i + 1] < tq) {
    // binary search from i
    i = static_cast<size_t>(std::upper_bound(t.begin() + static_cast<std::ptrdiff_t>(i), t.end(), tq) - t.begin());
    i = i == 0 ? 0 : std::min(i - 1, N - 1);
  }
  if (hint) *hint = i;
  const double tau = tq - t[i], v0 = std::sqrt(x[i]);
  sv = std::min(s[i + 1], s[i] + v0 * tau + 0.5 * u[i] * tau * tau);
  sd = std::max(0.0, v0 + u[i] * tau);
  sdd = u[i];
}

double rest_to_rest_lower_bound(const Eigen::VectorXd& V, const MotionLimits& lim, int locked) {
  double T = 0;
  for (int j = 0; j < V.size(); ++j) {
    if (j == locked || !(V(j) > 0)) continue;
    const double v = lim.velocity(j), a = lim.acceleration(j);
    T = std::max(T, V(j) < v * v / a ? 2 * std::sqrt(V(j) / a) : V(j) / v + v / a);
  }
  return T;
}

}  // namespace freeswing
