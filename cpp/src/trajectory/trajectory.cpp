#include "freeswing/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/ik/locked_arm.hpp"
#include "freeswing/trajectory/time_optimal.hpp"

namespace freeswing {

namespace {

struct DensePoint {
  double s;  // arc length within its segment
  Eigen::VectorXd q;
};

struct Segment {
  Eigen::Vector3d a, b, u;
  double L = 0;
  std::vector<DensePoint> pts;
  TimeLaw law;  // the time-optimal law in s over the dense points
};

// The time law's limits are these fractions of the robot's: room for what the grid does not see
// between its points (the samples are then measured against the full limits).
constexpr double kLawLimitScale = 0.998;

// q' and q'' at the points of a path q(s) from the parabola through each point and its
// neighbours (the first and last from the parabola of their three nearest points).
void path_derivatives(const std::vector<double>& s, const Eigen::MatrixXd& q, Eigen::MatrixXd& dq,
                      Eigen::MatrixXd& ddq) {
  const Eigen::Index N = static_cast<Eigen::Index>(s.size());
  dq.resize(q.rows(), N), ddq.resize(q.rows(), N);
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::Index c = std::clamp<Eigen::Index>(i, 1, N - 2);
    const double x0 = s[c - 1], x1 = s[c], x2 = s[c + 1], x = s[i];
    const double d0 = (x0 - x1) * (x0 - x2), d1 = (x1 - x0) * (x1 - x2), d2 = (x2 - x0) * (x2 - x1);
    dq.col(i) = ((2 * x - x1 - x2) / d0) * q.col(c - 1) + ((2 * x - x0 - x2) / d1) * q.col(c) +
                ((2 * x - x0 - x1) / d2) * q.col(c + 1);
    ddq.col(i) = (2 / d0) * q.col(c - 1) + (2 / d1) * q.col(c) + (2 / d2) * q.col(c + 1);
  }
}

}  // namespace

bool track_pose(const Robot& robot, int locked, Eigen::VectorXd& q, const Eigen::Vector3d& p,
                const Eigen::Matrix3d& R, double tol, int iters) {
  const int n = robot.n();
  JacobianMat J;
  Frame F;
  for (int it = 0; it < iters; ++it) {
    jacobian(robot, q.data(), J, &F);
    Eigen::Matrix<double, 6, 1> e;
    e << p - F.p, rotation_error(R, F.R);
    if (e.head<3>().norm() < tol && e.tail<3>().norm() < tol) {
      for (int i = 0; i < n; ++i)
        if (!within_limits(robot.joints()[i], q(i)))
          return false;
      return true;
    }
    JacobianMat Jr(6, n - 1);
    for (int i = 0, c = 0; i < n; ++i)
      if (i != locked) Jr.col(c++) = J.col(i);
    // Least squares (exact for the square 6 × 6 case); damped near singularities.
    Eigen::MatrixXd A = Jr * Jr.transpose();
    A.diagonal().array() += 1e-12;
    Eigen::VectorXd dx = Jr.transpose() * A.ldlt().solve(e);
    for (int i = 0, c = 0; i < n; ++i)
      if (i != locked) q(i) += dx(c++);
  }
  return false;
}

void central_differences(const std::vector<double>& t, const std::vector<Eigen::VectorXd>& q,
                         std::vector<Eigen::VectorXd>& qd, std::vector<Eigen::VectorXd>& qdd) {
  const size_t T = t.size();
  const Eigen::Index n = T ? q[0].size() : 0;
  qd.assign(T, Eigen::VectorXd::Zero(n));
  qdd.assign(T, Eigen::VectorXd::Zero(n));
  for (size_t m = 1; m + 1 < T; ++m) {
    const double h1 = t[m] - t[m - 1], h2 = t[m + 1] - t[m];
    qd[m] = (q[m + 1] - q[m - 1]) / (h1 + h2);
    qdd[m] = 2.0 * ((q[m + 1] - q[m]) / h2 - (q[m] - q[m - 1]) / h1) / (h1 + h2);
  }
  if (T >= 2) {  // from rest over the first interval, to rest over the last
    const double h0 = t[1] - t[0], h1 = t[T - 1] - t[T - 2];
    qdd[0] = 2.0 * (q[1] - q[0]) / (h0 * h0);
    qdd[T - 1] = 2.0 * (q[T - 2] - q[T - 1]) / (h1 * h1);
  }
}

namespace {

// A joint-space curve of straight pieces and quadratic Bézier blends, parameterised by s with
// |dq/ds| = 1 on the lines; q' is continuous at the joins (a blend of half-size r from A = W − r·u_in
// to B = W + r·u_out has s-length 2r and q' = u_in, u_out at its ends), q'' jumps there.
struct JointCurve {
  struct Piece {
    bool blend = false;
    Eigen::VectorXd a, b, c;  // line: from a along unit b; blend: A, W, B
    double s0 = 0, len = 0;
  };
  std::vector<Piece> pieces;
  double length = 0;

  void add_line(const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    const double L = (to - from).norm();
    if (!(L > 1e-12)) return;
    pieces.push_back({false, from, (to - from) / L, to, length, L});
    length += L;
  }
  void add_blend(const Eigen::VectorXd& A, const Eigen::VectorXd& W, const Eigen::VectorXd& B, double r) {
    if (!(r > 1e-12)) return;
    pieces.push_back({true, A, W, B, length, 2 * r});
    length += 2 * r;
  }
  Eigen::VectorXd end() const { return pieces.back().c; }
  void eval(size_t k, double s, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq) const {
    const Piece& p = pieces[k];
    const double sl = std::clamp(s - p.s0, 0.0, p.len);
    if (!p.blend) {
      q = p.a + sl * p.b, dq = p.b, ddq.setZero(p.a.size());
      return;
    }
    const double tau = sl / p.len;
    q = (1 - tau) * (1 - tau) * p.a + 2 * tau * (1 - tau) * p.b + tau * tau * p.c;
    dq = (2 * (1 - tau) * (p.b - p.a) + 2 * tau * (p.c - p.b)) / p.len;
    ddq = 2 * (p.a - 2 * p.b + p.c) / (p.len * p.len);
  }
  // q at s (piece: a search hint, kept)
  Eigen::VectorXd at(double s, size_t& piece) const {
    piece = std::min(piece, pieces.size() - 1);
    if (pieces[piece].s0 > s) piece = 0;
    while (piece + 1 < pieces.size() && pieces[piece + 1].s0 <= s) ++piece;
    Eigen::VectorXd q, dq, ddq;
    eval(piece, s, q, dq, ddq);
    return q;
  }
  // The time law's limits on a grid with the pieces' ends as points; at a join both pieces' q''
  // are limited (two rows each).
  PathLimits limits(const MotionLimits& lim, int locked, LockedArm* arm) const {
    std::vector<double> s{0.0};
    std::vector<size_t> left{0}, right{0};
    for (size_t k = 0; k < pieces.size(); ++k) {
      const int m = std::max(16, static_cast<int>(std::ceil(1000.0 * pieces[k].len / length)));
      for (int i = 1; i <= m; ++i) {
        s.push_back(i == m ? pieces[k].s0 + pieces[k].len : pieces[k].s0 + pieces[k].len * i / m);
        left.push_back(k), right.push_back(i == m && k + 1 < pieces.size() ? k + 1 : k);
      }
    }
    const Eigen::Index N = static_cast<Eigen::Index>(s.size()), n = pieces[0].a.size();
    Eigen::MatrixXd Q(n, N), dQ(n, N), ddQL(n, N), ddQR(n, N);
    Eigen::VectorXd q, dq, ddq;
    for (Eigen::Index i = 0; i < N; ++i) {
      eval(right[i], s[i], q, dq, ddq);
      Q.col(i) = q, dQ.col(i) = dq, ddQR.col(i) = ddq;
      eval(left[i], s[i], q, dq, ddq);
      ddQL.col(i) = ddq;
    }
    PathLimits P = joint_path_limits(s, Q, dQ, ddQR, lim, locked, arm, kLawLimitScale);
    if (ddQL == ddQR) return P;
    const PathLimits PL = joint_path_limits(s, Q, dQ, ddQL, lim, locked, arm, kLawLimitScale);
    auto stack = [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
      Eigen::MatrixXd M(A.rows() + B.rows(), A.cols());
      M << A, B;
      return M;
    };
    P.a = stack(P.a, PL.a), P.b = stack(P.b, PL.b), P.lo = stack(P.lo, PL.lo), P.hi = stack(P.hi, PL.hi);
    P.rows *= 2;
    return P;
  }
};

// The path through its vertices with each interior vertex blended: half-size r_k = fraction ×
// half the shorter of its two segments (so two blends never overlap on a segment).
JointCurve blended_curve(const std::vector<Eigen::VectorXd>& pts, double fraction) {
  const size_t m = pts.size();
  std::vector<double> r(m, 0.0);
  for (size_t k = 1; k + 1 < m; ++k)
    r[k] = fraction * 0.5 * std::min((pts[k] - pts[k - 1]).norm(), (pts[k + 1] - pts[k]).norm());
  JointCurve C;
  Eigen::VectorXd from = pts[0];
  for (size_t k = 1; k + 1 < m; ++k) {
    const Eigen::VectorXd uin = (pts[k] - pts[k - 1]).normalized(), uout = (pts[k + 1] - pts[k]).normalized();
    const Eigen::VectorXd A = pts[k] - r[k] * uin, B = pts[k] + r[k] * uout;
    C.add_line(from, A);
    C.add_blend(A, pts[k], B, r[k]);
    from = B;
  }
  C.add_line(from, pts[m - 1]);
  return C;
}

}  // namespace

// Why no speed meets the torque limits, if gravity alone exceeds one at a configuration (the
// columns of Q), or "".
std::string gravity_refusal(const Robot& robot, LockedArm& arm, const MotionLimits& lim, const Eigen::MatrixXd& Q) {
  const int d = arm.dof();
  MatJ M;
  VecJ h, g, qf(d), zero = VecJ::Zero(d);
  double worst = 1, load = 0;
  int joint = -1;
  for (Eigen::Index m = 0; m < Q.cols(); ++m) {
    for (int c = 0; c < d; ++c) qf(c) = Q(arm.free_joints()[c], m);
    arm.evaluate(qf.data(), zero.data(), M, h, g);
    for (int c = 0; c < d; ++c) {
      const int i = arm.free_joints()[c];
      if (lim.has_torque(i) && std::abs(g(c)) / lim.torque(i) >= worst)
        worst = std::abs(g(c)) / lim.torque(i), load = std::abs(g(c)), joint = i;
    }
  }
  if (joint < 0) return "";
  std::ostringstream s;  // the joint furthest above its limit
  s << "trajectory: holding " << robot.joints()[joint].name << " against gravity takes " << load
    << " N m on the path, above its torque limit " << lim.torque(joint) << " N m";
  return s.str();
}

// 3. Samples every `dt` (at most) along each segment's timing law at its time scale slow[sg]
// (plan(sg, slow) → the segment's duration, at(sg, t, last) → q at t of it), measures them
// against the limits (central differences, the interval speeds a controller interpolating the
// samples commands, inverse-dynamics torque), slows down the segments that exceed one (time × c:
// speed / c, dynamic torque and acceleration / c²; gravity torque unchanged) and repeats. Returns
// why the limits cannot be met at any speed (gravity alone above a torque limit), or "".
template <class PlanFn, class AtFn>
std::string sample_within_limits(const Robot& robot, int locked, double q_locked, const MotionLimits& lim,
                                 const TrajectoryOptions& opt, std::vector<double>& slow, PlanFn plan,
                                 AtFn at, Trajectory& out) {
  const int n = robot.n();
  const Eigen::VectorXd& vmax = lim.velocity;
  const Eigen::VectorXd& amax = lim.acceleration;
  LockedArm arm(robot, locked, q_locked, opt.gravity);
  std::vector<int> free = arm.free_joints();
  const int d = arm.dof();
  MatJ M;
  VecJ h, g, qf(d), dqf(d), ddqf(d);
  bool any_torque = false;
  for (int i = 0; i < n; ++i) any_torque |= i != locked && lim.has_torque(i);
  const size_t nseg = slow.size();
  const double tol = 1 + opt.limit_tolerance;
  std::vector<double> dur(nseg);
  std::string torque_refusal;
  for (int round = 0;; ++round) {
    out.t.clear(), out.q.clear(), out.segment.clear();
    // The output samples, counted in floating point before they are made (caps.hpp): their
    // count and their memory (q, qd, qdd, τ and the CSV text, ~64 bytes per joint and sample).
    double samples = 1;
    for (size_t sg = 0; sg < nseg; ++sg) samples += std::ceil((dur[sg] = plan(sg, slow[sg])) / opt.dt);
    caps::check_count(samples, caps::kTrajectorySamples, "dt", "the trajectory samples (duration / dt)");
    caps::check_count(samples * (64.0 * n + 64), opt.memory_cap_bytes, "dt", "the trajectory's memory in bytes");
    double t0 = 0;
    for (size_t sg = 0; sg < nseg; ++sg) {
      const double T = dur[sg];
      const std::int64_t steps =
          std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(T / opt.dt - 1e-9)));
      for (std::int64_t m = (sg == 0 ? 0 : 1); m <= steps; ++m) {
        Eigen::VectorXd qn = at(sg, T * m / steps, m == steps);
        qn(locked) = q_locked;
        out.t.push_back(t0 + T * m / steps);
        out.q.push_back(std::move(qn));
        out.segment.push_back(static_cast<int>(sg));
      }
      t0 += T;
    }
    out.duration = t0;
    central_differences(out.t, out.q, out.qd, out.qdd);
    const size_t T = out.t.size();
    out.tau.assign(T, Eigen::VectorXd::Zero(n));
    out.peak_torque = Eigen::VectorXd::Zero(n);
    out.max_velocity_ratio = out.max_acceleration_ratio = 0;
    out.max_torque_ratio = any_torque ? 0.0 : NAN;
    std::vector<double> need(nseg, 1.0);
    torque_refusal.clear();
    for (size_t m = 0; m < T; ++m) {
      double rv = 0, ra = 0, rt = 0;
      for (int i = 0; i < n; ++i) {
        if (i == locked) continue;
        rv = std::max(rv, std::abs(out.qd[m](i)) / vmax(i));
        ra = std::max(ra, std::abs(out.qdd[m](i)) / amax(i));
        // what a controller interpolating the samples commands over the next interval
        if (m + 1 < T)
          rv = std::max(rv, std::abs(out.q[m + 1](i) - out.q[m](i)) / (out.t[m + 1] - out.t[m]) / vmax(i));
      }
      for (int c = 0; c < d; ++c) {
        qf(c) = out.q[m](free[c]);
        dqf(c) = out.qd[m](free[c]);
        ddqf(c) = out.qdd[m](free[c]);
      }
      arm.evaluate(qf.data(), dqf.data(), M, h, g);
      const VecJ tau = M * ddqf + h + g;
      for (int c = 0; c < d; ++c) {
        const int i = free[c];
        out.tau[m](i) = tau(c);
        out.peak_torque(i) = std::max(out.peak_torque(i), std::abs(tau(c)));
        if (!lim.has_torque(i)) continue;
        out.max_torque_ratio = std::max(out.max_torque_ratio, std::abs(tau(c)) / lim.torque(i));
        const double room = lim.torque(i) - std::abs(g(c));
        if (room <= 0) {
          std::ostringstream s;
          s << "trajectory: holding " << robot.joints()[i].name << " against gravity takes " << std::abs(g(c))
            << " N m at t = " << out.t[m] << " s, above its torque limit " << lim.torque(i) << " N m";
          torque_refusal = s.str();
        } else {
          rt = std::max(rt, std::abs(tau(c) - g(c)) / room);
        }
      }
      out.max_velocity_ratio = std::max(out.max_velocity_ratio, rv);
      out.max_acceleration_ratio = std::max(out.max_acceleration_ratio, ra);
      const double c = std::max({rv, std::sqrt(ra), std::sqrt(rt)});
      // A sample at a junction belongs to both segments it joins.
      const int sg = out.segment[m];
      need[sg] = std::max(need[sg], c);
      if (m + 1 < T && out.segment[m + 1] != sg) need[out.segment[m + 1]] = std::max(need[out.segment[m + 1]], c);
    }
    if (!torque_refusal.empty()) break;
    bool slowed = false;
    for (size_t sg = 0; sg < nseg; ++sg)
      if (need[sg] > tol) slow[sg] *= need[sg] * 1.001, slowed = true;
    if (!slowed || round >= 12) break;
    ++out.slowdowns;
  }
  return torque_refusal;
}

// The checks both entry points share (the failed joint and the options sample_within_limits
// reads) and the limits the samples are measured against: the options' own, else the robot
// file's. Starts `out` with the options used, limits included.
MotionLimits checked_limits(const Robot& robot, int locked, const TrajectoryOptions& opt, Trajectory& out) {
  const int n = robot.n();
  require(locked >= 0 && locked < n, "failed_joint: out of range");
  require(std::isfinite(opt.dt) && opt.dt > 0, "trajectory options: dt must be finite and > 0");
  require(std::isfinite(opt.path_tolerance) && opt.path_tolerance > 0,
          "path_tolerance: must be a finite length > 0 (m)");
  require(std::isfinite(opt.memory_cap_bytes) && opt.memory_cap_bytes > 0, "memory_cap: must be > 0");
  require(opt.gravity.allFinite(), "gravity: must be finite");
  require(std::isfinite(opt.blend_fraction) && opt.blend_fraction > 0 && opt.blend_fraction <= 1,
          "blend_fraction: must be in (0, 1]");
  require(std::isfinite(opt.limit_tolerance) && opt.limit_tolerance >= 0, "limit_tolerance: must be >= 0");
  MotionLimits lim = opt.limits.n() ? opt.limits : motion_limits(robot);
  require(lim.n() == n, "limits: expected " + std::to_string(n) + " joints");
  out.options = opt;
  out.options.limits = lim;
  return lim;
}

// The rest-to-rest lower bound of any timing of the written joint path (its total variation).
double written_lower_bound(const Trajectory& out, const MotionLimits& lim, int locked) {
  if (out.q.empty()) return 0;
  Eigen::VectorXd V = Eigen::VectorXd::Zero(out.q[0].size());
  for (size_t m = 1; m < out.q.size(); ++m) V += (out.q[m] - out.q[m - 1]).cwiseAbs();
  return rest_to_rest_lower_bound(V, lim, locked);
}

// Why the sampled limits are exceeded, or "" (after sample_within_limits).
std::string limits_message(const Trajectory& out, const MotionLimits& lim, int locked, double tol) {
  bool any_torque = false;
  for (int i = 0; i < lim.n(); ++i) any_torque |= i != locked && lim.has_torque(i);
  if (out.max_velocity_ratio <= tol && out.max_acceleration_ratio <= tol && (!any_torque || out.max_torque_ratio <= tol))
    return "";
  std::ostringstream m;
  m << "trajectory: the joint limits are exceeded after " << out.slowdowns
    << " slow-downs (speed " << out.max_velocity_ratio << ", acceleration " << out.max_acceleration_ratio
    << ", torque " << out.max_torque_ratio << " of the limits)";
  return m.str();
}

Trajectory joint_trajectory(const Robot& robot, int locked, const Eigen::VectorXd& q_start,
                            const std::vector<Eigen::Vector3d>& waypoints,
                            const Eigen::Matrix3d& attitude, const TrajectoryOptions& opt) {
  const int n = robot.n();
  Trajectory out;
  const MotionLimits lim = checked_limits(robot, locked, opt, out);
  robot.check_q(q_start, "q_start");
  require(waypoints.size() >= 2, "waypoints: need at least two points");
  for (const auto& w : waypoints) require(w.allFinite(), "waypoints: must be finite (m)");
  require(attitude.allFinite() &&
              (attitude * attitude.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6,
          "attitude: not a rotation matrix");
  require(std::isfinite(opt.ds) && opt.ds > 0 && std::isfinite(opt.max_joint_step) && opt.max_joint_step > 0,
          "trajectory options: ds, max_joint_step must be finite and > 0");
  // The dense IK points, counted in floating point before any work (caps.hpp).
  double length = 0;
  for (size_t seg = 0; seg + 1 < waypoints.size(); ++seg) length += (waypoints[seg + 1] - waypoints[seg]).norm();
  caps::check_count(length / opt.ds, caps::kTrajectoryPoints, "ds", "the dense IK points (path length / ds)");

  const Frame F0 = fk(robot, q_start.data());
  if ((F0.p - waypoints[0]).norm() > 1e-6 || rotation_error(attitude, F0.R).norm() > 1e-6) {
    out.message = "q_start: its end-effector pose is not the first waypoint with the given attitude";
    return out;
  }
  bool any_torque = false;
  for (int i = 0; i < n; ++i) any_torque |= i != locked && lim.has_torque(i);
  LockedArm torque_arm(robot, locked, q_start(locked), opt.gravity);

  // 1–2. Dense IK along each segment and its nominal timing bounds.
  // A run of collinear segments (the same direction within 1e-9) is one straight segment: the
  // arm stops only where the path turns (a corner: every timing of the exact path stops there).
  // first[w] .. last[w]: the waypoint segments (0-based) it covers, for the messages.
  std::vector<size_t> keep{0};
  for (size_t w = 1; w < waypoints.size(); ++w)
    if ((waypoints[w] - waypoints[keep.back()]).norm() >= 1e-12) keep.push_back(w);
  if (keep.size() >= 2 && keep.back() != waypoints.size() - 1) keep.back() = waypoints.size() - 1;
  std::vector<size_t> corner{keep[0]};
  for (size_t k = 1; k + 1 < keep.size(); ++k) {
    const Eigen::Vector3d u0 = (waypoints[keep[k]] - waypoints[corner.back()]).normalized();
    const Eigen::Vector3d u1 = (waypoints[keep[k + 1]] - waypoints[keep[k]]).normalized();
    if ((u1 - u0).norm() > 1e-9) corner.push_back(keep[k]);
  }
  if (keep.size() >= 2) corner.push_back(keep.back());
  std::vector<Segment> segs;
  Eigen::VectorXd q = q_start;
  for (size_t c = 0; c + 1 < corner.size(); ++c) {
    Segment S;
    S.a = waypoints[corner[c]], S.b = waypoints[corner[c + 1]];
    S.L = (S.b - S.a).norm();
    if (S.L < 1e-12) continue;
    S.u = (S.b - S.a) / S.L;
    const std::string seg_name = corner[c + 1] - corner[c] == 1 ? "segment " + std::to_string(corner[c] + 1)
        : "segments " + std::to_string(corner[c] + 1) + "-" + std::to_string(corner[c + 1]);
    S.pts.push_back({0.0, q});
    const double ds = std::min(opt.ds, S.L / 256);  // enough grid points for the time law
    double s = 0, h = ds;
    while (s < S.L - 1e-12) {
      const double s1 = std::min(S.L, s + h);
      Eigen::VectorXd q1 = S.pts.back().q;
      const bool conv = track_pose(robot, locked, q1, S.a + s1 * S.u, attitude, opt.ik_tolerance);
      const double step = (q1 - S.pts.back().q).cwiseAbs().maxCoeff();
      if (conv && step <= opt.max_joint_step) {
        S.pts.push_back({s1, q1});
        s = s1;
        h = std::min(ds, h * 2);
      } else if (h > ds * 1e-4) {
        h *= 0.5;
      } else {
        std::ostringstream m;
        m << "trajectory: " << seg_name << " cannot be followed on one IK branch at "
          << s << " m of " << S.L << " m (" << (conv ? "joint jump: near a singularity"
                                                     : "no IK solution within the joint limits")
          << ")";
        out.message = m.str();
        out.unfollowed_at = S.a + std::min(S.L, s + h) * S.u;  // just past the last point followed
        return out;  // no partial trajectory
      }
    }
    out.dense_points += static_cast<int>(S.pts.size());
    // 2. The time-optimal law in s over the dense points.
    std::vector<double> sg(S.pts.size());
    Eigen::MatrixXd Q(n, static_cast<Eigen::Index>(S.pts.size())), dQ, ddQ;
    for (size_t k = 0; k < S.pts.size(); ++k) sg[k] = S.pts[k].s, Q.col(static_cast<Eigen::Index>(k)) = S.pts[k].q;
    path_derivatives(sg, Q, dQ, ddQ);
    S.law = time_optimal_law(joint_path_limits(sg, Q, dQ, ddQ, lim, locked, any_torque ? &torque_arm : nullptr,
                                               kLawLimitScale));
    if (!S.law.ok) {
      out.message = any_torque ? gravity_refusal(robot, torque_arm, lim, Q) : "";
      if (out.message.empty()) out.message = S.law.message + " on " + seg_name;
      return out;
    }
    out.time_law_duration += S.law.duration;
    q = S.pts.back().q;
    segs.push_back(std::move(S));
  }
  if (segs.empty()) {  // a zero-length path: the arm stays where it is
    out.t.push_back(0.0);
    out.q.push_back(q_start);
    out.qd.assign(1, Eigen::VectorXd::Zero(n));
    out.qdd.assign(1, Eigen::VectorXd::Zero(n));
    out.segment.push_back(0);
    out.ok = true;
    return out;
  }

  // 3. Sample, measure, slow down the segments that exceed a limit, repeat.
  std::vector<double> slow(segs.size(), 1.0);
  std::vector<double> scale(segs.size(), 1.0);
  size_t k = 0, k_seg = SIZE_MAX, law_hint = 0;  // the dense point before the last sample, in segment k_seg
  const std::string refusal = sample_within_limits(
      robot, locked, q_start(locked), lim, opt, slow,
      [&](size_t sg, double c) {
        scale[sg] = c;
        return segs[sg].law.duration * c;
      },
      [&](size_t sg, double t, bool last) -> Eigen::VectorXd {
        const Segment& S = segs[sg];
        if (sg != k_seg || t == 0) k = 0, k_seg = sg, law_hint = 0;
        double sv, sd, sa;
        S.law.at(t / scale[sg], sv, sd, sa, &law_hint);
        while (k + 2 < S.pts.size() && S.pts[k + 1].s < sv) ++k;
        const double w = std::clamp((sv - S.pts[k].s) / (S.pts[k + 1].s - S.pts[k].s), 0.0, 1.0);
        Eigen::VectorXd qs = (1 - w) * S.pts[k].q + w * S.pts[k + 1].q;
        // Exactly on the path: Newton from the interpolation (if it fails, the interpolation
        // stays and the path check below reports the deviation).
        if (last) return S.pts.back().q;
        Eigen::VectorXd qn = qs;
        if (t > 0 && !track_pose(robot, locked, qn, S.a + sv * S.u, attitude, opt.ik_tolerance)) qn = qs;
        return qn;
      },
      out);
  out.message = refusal;
  out.lower_bound = written_lower_bound(out, lim, locked);

  // The end-effector at the samples and midway between them (where a controller interpolating
  // the samples goes).
  auto path_error = [&](const Eigen::VectorXd& qs, int sg) {
    const Frame F = fk(robot, qs.data());
    const Segment& S = segs[sg];
    const double along = std::clamp((F.p - S.a).dot(S.u), 0.0, S.L);
    return std::make_pair((F.p - (S.a + along * S.u)).norm(), rotation_error(attitude, F.R).norm());
  };
  double mid_error = 0;
  for (size_t m = 0; m < out.t.size(); ++m) {
    const auto [e, ea] = path_error(out.q[m], out.segment[m]);
    out.max_path_error = std::max(out.max_path_error, e);
    out.max_attitude_error = std::max(out.max_attitude_error, ea);
    if (m + 1 < out.t.size()) {
      const auto [em, eam] = path_error(0.5 * (out.q[m] + out.q[m + 1]), out.segment[m + 1]);
      mid_error = std::max(mid_error, em);
      out.max_path_error = std::max(out.max_path_error, em);
      out.max_attitude_error = std::max(out.max_attitude_error, eam);
    }
  }
  if (!out.message.empty()) return out;
  std::ostringstream m;
  if (out.max_path_error > opt.path_tolerance) {
    m << "trajectory: FK deviates " << out.max_path_error << " m from the path (tolerance "
      << opt.path_tolerance << " m); "
      << (mid_error >= out.max_path_error ? "between samples: use a smaller dt" : "use a smaller ds");
  }
  out.message = m.str();
  if (out.message.empty()) out.message = limits_message(out, lim, locked, 1 + opt.limit_tolerance);
  out.ok = out.message.empty();
  return out;
}

Trajectory joint_path_trajectory(const Robot& robot, int locked, const std::vector<Eigen::VectorXd>& path,
                                 const Eigen::Vector3d& goal, const Eigen::Matrix3d& goal_attitude,
                                 const TrajectoryOptions& opt) {
  const int n = robot.n();
  Trajectory out;
  const MotionLimits lim = checked_limits(robot, locked, opt, out);
  require(path.size() >= 1, "joint_path: need at least one configuration");
  for (size_t k = 0; k < path.size(); ++k) {
    robot.check_q(path[k], "joint_path[" + std::to_string(k) + "]");
    require(path[k](locked) == path[0](locked),
            "joint_path[" + std::to_string(k) + "]: the locked joint " + robot.joints()[locked].name + " moves");
  }
  require(goal.allFinite() && goal_attitude.allFinite(), "goal: must be finite");
  out.joint_path = true;
  // The path's vertices (repeats dropped) and what the arm flies between rests: each straight
  // segment on its own (corners: stop; the samples stay on the segments the planner certified),
  // or the whole path with its interior vertices blended (corners: blend; the caller certifies
  // the samples' motion, treatment.cpp).
  std::vector<Eigen::VectorXd> pts{path[0]};
  for (size_t k = 1; k < path.size(); ++k)
    if ((path[k] - pts.back()).cwiseAbs().maxCoeff() > 0) pts.push_back(path[k]);
  std::vector<JointCurve> flights;
  if (opt.corners == Corners::blend && pts.size() >= 3) {
    flights.push_back(blended_curve(pts, opt.blend_fraction));
    out.corners_blended = true;
  } else {
    for (size_t k = 0; k + 1 < pts.size(); ++k) {
      JointCurve c;
      c.add_line(pts[k], pts[k + 1]);
      flights.push_back(std::move(c));
    }
  }
  if (flights.empty()) {
    out.t.push_back(0.0);
    out.q.push_back(path[0]);
    out.qd.assign(1, Eigen::VectorXd::Zero(n));
    out.qdd.assign(1, Eigen::VectorXd::Zero(n));
    out.tau.assign(1, Eigen::VectorXd::Zero(n));
    out.segment.push_back(0);
  } else {
    // Each flight timed rest-to-rest by the time-optimal law (a straight segment without a
    // torque limit: the synchronised trapezoid of the slowest joint).
    bool any_torque = false;
    for (int i = 0; i < n; ++i) any_torque |= i != locked && lim.has_torque(i);
    LockedArm torque_arm(robot, locked, path[0](locked), opt.gravity);
    std::vector<TimeLaw> laws(flights.size());
    for (size_t sg = 0; sg < flights.size(); ++sg) {
      laws[sg] = time_optimal_law(flights[sg].limits(lim, locked, any_torque ? &torque_arm : nullptr));
      if (!laws[sg].ok) {
        Eigen::MatrixXd Q(n, static_cast<Eigen::Index>(pts.size()));
        for (size_t k = 0; k < pts.size(); ++k) Q.col(static_cast<Eigen::Index>(k)) = pts[k];
        out.message = any_torque ? gravity_refusal(robot, torque_arm, lim, Q) : "";
        if (out.message.empty()) out.message = laws[sg].message + " on segment " + std::to_string(sg + 1);
        return out;
      }
      out.time_law_duration += laws[sg].duration;
    }
    std::vector<double> slow(flights.size(), 1.0), scale(flights.size(), 1.0);
    size_t hint = 0, piece = 0;
    out.message = sample_within_limits(
        robot, locked, path[0](locked), lim, opt, slow,
        [&](size_t sg, double c) {
          scale[sg] = c;
          return laws[sg].duration * c;
        },
        [&](size_t sg, double t, bool last) -> Eigen::VectorXd {
          const JointCurve& C = flights[sg];
          if (last) return C.end();
          if (t <= laws[sg].t[1] * scale[sg]) hint = 0, piece = 0;
          double sv, sd, sa;
          laws[sg].at(t / scale[sg], sv, sd, sa, &hint);
          return C.at(sv, piece);
        },
        out);
  }
  out.lower_bound = written_lower_bound(out, lim, locked);
  const Frame F = fk(robot, out.q.back().data());
  out.max_path_error = (F.p - goal).norm();
  out.max_attitude_error = rotation_error(goal_attitude, F.R).norm();
  if (!out.message.empty()) return out;
  std::ostringstream m;
  if (out.max_path_error > opt.path_tolerance || out.max_attitude_error > kGoalAttitudeTolerance) {
    m << "trajectory: the joint path ends " << out.max_path_error << " m and " << out.max_attitude_error
      << " rad from the goal pose (tolerance " << opt.path_tolerance << " m, " << kGoalAttitudeTolerance << " rad)";
    out.message = m.str();
  } else {
    out.message = limits_message(out, lim, locked, 1 + opt.limit_tolerance);
  }
  out.ok = out.message.empty();
  return out;
}

}  // namespace freeswing
