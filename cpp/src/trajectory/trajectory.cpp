#include "freeswing/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"

namespace freeswing {

namespace {

struct DensePoint {
  double s;  // arc length within its segment
  Eigen::VectorXd q;
};

// Trapezoidal rest-to-rest profile over length L with speed v and acceleration a.
struct Trapezoid {
  double L, v, a, t_acc, t_flat, T;
  Trapezoid(double L_, double v_, double a_) : L(L_), v(v_), a(a_) {
    if (v * v / a > L) v = std::sqrt(L * a);  // triangle
    t_acc = v / a;
    t_flat = (L - v * t_acc) / v;
    T = 2 * t_acc + t_flat;
  }
  void at(double t, double& s, double& sd) const {
    if (t <= t_acc) {
      s = 0.5 * a * t * t, sd = a * t;
    } else if (t <= t_acc + t_flat) {
      s = 0.5 * a * t_acc * t_acc + v * (t - t_acc), sd = v;
    } else {
      const double r = std::max(0.0, T - t);
      s = L - 0.5 * a * r * r, sd = a * r;
    }
  }
};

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

Trajectory joint_trajectory(const Robot& robot, int locked, const Eigen::VectorXd& q_start,
                            const std::vector<Eigen::Vector3d>& waypoints,
                            const Eigen::Matrix3d& attitude, const TrajectoryOptions& opt) {
  const int n = robot.n();
  require(locked >= 0 && locked < n, "failed_joint: out of range");
  robot.check_q(q_start, "q_start");
  require(waypoints.size() >= 2, "waypoints: need at least two points");
  for (const auto& w : waypoints) require(w.allFinite(), "waypoints: must be finite (m)");
  require(attitude.allFinite() &&
              (attitude * attitude.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6,
          "attitude: not a rotation matrix");
  require(std::isfinite(opt.ds) && opt.ds > 0 && std::isfinite(opt.dt) && opt.dt > 0 &&
              std::isfinite(opt.max_joint_step) && opt.max_joint_step > 0,
          "trajectory options: ds, dt, max_joint_step must be finite and > 0");
  require(std::isfinite(opt.path_tolerance) && opt.path_tolerance > 0,
          "path_tolerance: must be a finite length > 0 (m)");
  require(std::isfinite(opt.memory_cap_bytes) && opt.memory_cap_bytes > 0, "memory_cap: must be > 0");
  // The dense IK points, counted in floating point before any work (caps.hpp).
  double length = 0;
  for (size_t seg = 0; seg + 1 < waypoints.size(); ++seg) length += (waypoints[seg + 1] - waypoints[seg]).norm();
  caps::check_count(length / opt.ds, caps::kTrajectoryPoints, "ds", "the dense IK points (path length / ds)");

  Trajectory out;
  out.options = opt;
  const Frame F0 = fk(robot, q_start.data());
  if ((F0.p - waypoints[0]).norm() > 1e-6 || rotation_error(attitude, F0.R).norm() > 1e-6) {
    out.message = "q_start: its end-effector pose is not the first waypoint with the given attitude";
    return out;
  }
  Eigen::VectorXd vmax(n), amax(n);
  for (int i = 0; i < n; ++i) {
    const Joint& j = robot.joints()[i];
    vmax(i) = j.max_velocity > 0 ? j.max_velocity : opt.default_max_velocity;
    amax(i) = j.max_acceleration > 0 ? j.max_acceleration : opt.default_max_acceleration;
  }

  // 1–2. Per segment: dense IK points and the timing profile.
  struct Segment {
    size_t index;
    std::vector<DensePoint> pts;
    Trapezoid prof{1, 1, 1};
  };
  std::vector<Segment> segs;
  Eigen::VectorXd q = q_start;
  for (size_t seg = 0; seg + 1 < waypoints.size(); ++seg) {
    const Eigen::Vector3d a = waypoints[seg], b = waypoints[seg + 1];
    const double L = (b - a).norm();
    if (L < 1e-12) continue;
    const Eigen::Vector3d u = (b - a) / L;
    // 1. dense IK with adaptive refinement
    std::vector<DensePoint> pts{{0.0, q}};
    double s = 0, h = std::min(opt.ds, L);
    while (s < L - 1e-12) {
      const double s1 = std::min(L, s + h);
      Eigen::VectorXd q1 = pts.back().q;
      const bool conv = track_pose(robot, locked, q1, a + s1 * u, attitude, opt.ik_tolerance);
      const double step = (q1 - pts.back().q).cwiseAbs().maxCoeff();
      if (conv && step <= opt.max_joint_step) {
        pts.push_back({s1, q1});
        s = s1;
        h = std::min(opt.ds, h * 2);
      } else if (h > opt.ds * 1e-4) {
        h *= 0.5;
      } else {
        std::ostringstream m;
        m << "trajectory: segment " << seg + 1 << " cannot be followed on one IK branch at "
          << s << " m of " << L << " m (" << (conv ? "joint jump: near a singularity"
                                                  : "no IK solution within the joint limits")
          << ")";
        out.message = m.str();
        return out;  // no partial trajectory
      }
    }
    out.dense_points += static_cast<int>(pts.size());
    // 2. bounds of q'(s) and q''(s) from the dense points
    Eigen::VectorXd d1 = Eigen::VectorXd::Zero(n), d2 = Eigen::VectorXd::Zero(n);
    for (size_t k = 1; k < pts.size(); ++k) {
      const double dsk = pts[k].s - pts[k - 1].s;
      const Eigen::VectorXd g = (pts[k].q - pts[k - 1].q) / dsk;
      d1 = d1.cwiseMax(g.cwiseAbs());
      if (k + 1 < pts.size()) {
        const double ds2 = pts[k + 1].s - pts[k].s;
        const Eigen::VectorXd g2 = (pts[k + 1].q - pts[k].q) / ds2;
        d2 = d2.cwiseMax(((g2 - g) / (0.5 * (dsk + ds2))).cwiseAbs());
      }
    }
    d1 *= 1.05;
    d2 *= 1.05;
    double v = INFINITY, acc = INFINITY;
    for (int i = 0; i < n; ++i) {
      if (i == locked) continue;
      if (d1(i) > 0) v = std::min(v, vmax(i) / d1(i));
    }
    if (!std::isfinite(v)) v = 1.0;
    // Split a_max between the two terms: half to q'·s̈, half to q''·ṡ².
    for (int i = 0; i < n; ++i) {
      if (i == locked) continue;
      if (d2(i) > 0) v = std::min(v, std::sqrt(0.5 * amax(i) / d2(i)));
      if (d1(i) > 0) acc = std::min(acc, 0.5 * amax(i) / d1(i));
    }
    if (!std::isfinite(acc)) acc = 1.0;
    q = pts.back().q;
    segs.push_back({seg, std::move(pts), Trapezoid(L, v, acc)});
  }
  // The output samples, counted in floating point before they are made (caps.hpp): their count
  // and their memory (q, qd, qdd and the CSV text, ~64 bytes per joint and sample).
  double samples = 1;
  for (const Segment& S : segs) samples += std::ceil(S.prof.T / opt.dt);
  caps::check_count(samples, caps::kTrajectorySamples, "dt", "the trajectory samples (duration / dt)");
  caps::check_count(samples * (64.0 * n + 64), opt.memory_cap_bytes, "dt",
                    "the trajectory's memory in bytes");

  // 3. sample: q(s) linearly between dense points
  double t0 = 0;
  for (const Segment& S : segs) {
    const Trapezoid& prof = S.prof;
    const auto& pts = S.pts;
    const std::int64_t steps = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(prof.T / opt.dt)));
    size_t k = 0;
    for (std::int64_t m = (out.t.empty() ? 0 : 1); m <= steps; ++m) {
      const double t = prof.T * m / steps;
      double sv, sd;
      prof.at(t, sv, sd);
      while (k + 2 < pts.size() && pts[k + 1].s < sv) ++k;
      const double w = std::clamp((sv - pts[k].s) / (pts[k + 1].s - pts[k].s), 0.0, 1.0);
      out.t.push_back(t0 + t);
      out.q.push_back((1 - w) * pts[k].q + w * pts[k + 1].q);
      out.q.back()(locked) = q_start(locked);  // exactly, not up to interpolation rounding
      out.segment.push_back(static_cast<int>(S.index));
    }
    t0 += prof.T;
  }
  if (segs.empty()) {  // a zero-length path: the arm stays where it is
    out.t.push_back(0.0);
    out.q.push_back(q_start);
    out.segment.push_back(0);
  }
  // Velocities and accelerations by central differences on the samples (at rest at both ends:
  // the profile is rest-to-rest), then the checks on what a controller interpolating the samples
  // executes: velocities of each interval, accelerations at every sample (the end ones from
  // rest), and the end-effector both at the samples and midway between them.
  const size_t T = out.t.size();
  out.qd.assign(T, Eigen::VectorXd::Zero(n));
  out.qdd.assign(T, Eigen::VectorXd::Zero(n));
  for (size_t m = 1; m + 1 < T; ++m) {
    const double h1 = out.t[m] - out.t[m - 1], h2 = out.t[m + 1] - out.t[m];
    out.qd[m] = (out.q[m + 1] - out.q[m - 1]) / (h1 + h2);
    out.qdd[m] = 2.0 * ((out.q[m + 1] - out.q[m]) / h2 - (out.q[m] - out.q[m - 1]) / h1) / (h1 + h2);
  }
  if (T >= 2) {  // from rest over the first interval, to rest over the last
    const double h0 = out.t[1] - out.t[0], h1 = out.t[T - 1] - out.t[T - 2];
    out.qdd[0] = 2.0 * (out.q[1] - out.q[0]) / (h0 * h0);
    out.qdd[T - 1] = 2.0 * (out.q[T - 2] - out.q[T - 1]) / (h1 * h1);
  }
  auto path_error = [&](const Eigen::VectorXd& qs, int sg) {
    const Frame F = fk(robot, qs.data());
    const Eigen::Vector3d a = waypoints[sg], b = waypoints[sg + 1];
    const Eigen::Vector3d u = (b - a).normalized();
    const double along = std::clamp((F.p - a).dot(u), 0.0, (b - a).norm());
    out.max_path_error = std::max(out.max_path_error, (F.p - (a + along * u)).norm());
    out.max_attitude_error = std::max(out.max_attitude_error, rotation_error(attitude, F.R).norm());
  };
  double mid_error = 0;
  for (size_t m = 0; m < T; ++m) {
    path_error(out.q[m], out.segment[m]);
    if (m + 1 < T) {
      const double before = out.max_path_error;
      out.max_path_error = 0;
      path_error(0.5 * (out.q[m] + out.q[m + 1]), out.segment[m + 1]);
      mid_error = std::max(mid_error, out.max_path_error);
      out.max_path_error = std::max(before, out.max_path_error);
      const double h = out.t[m + 1] - out.t[m];
      for (int i = 0; i < n; ++i)
        out.max_velocity_ratio = std::max(out.max_velocity_ratio, std::abs(out.q[m + 1](i) - out.q[m](i)) / h / vmax(i));
    }
    for (int i = 0; i < n; ++i) {
      out.max_velocity_ratio = std::max(out.max_velocity_ratio, std::abs(out.qd[m](i)) / vmax(i));
      out.max_acceleration_ratio = std::max(out.max_acceleration_ratio, std::abs(out.qdd[m](i)) / amax(i));
    }
  }
  out.duration = t0;
  out.ok = out.max_path_error <= opt.path_tolerance;
  if (!out.ok) {
    std::ostringstream m;
    m << "trajectory: FK deviates " << out.max_path_error << " m from the path (tolerance "
      << opt.path_tolerance << " m); "
      << (mid_error >= out.max_path_error ? "between samples: use a smaller dt" : "use a smaller ds");
    out.message = m.str();
  }
  return out;
}

}  // namespace freeswing
