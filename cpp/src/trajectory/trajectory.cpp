#include "freeswing/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/motion_profile.hpp"
#include "freeswing/ik/locked_arm.hpp"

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
  double v = 1, acc = 1;  // nominal arc-length speed and acceleration bounds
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
  require(std::isfinite(opt.limit_tolerance) && opt.limit_tolerance >= 0, "limit_tolerance: must be >= 0");
  MotionLimits lim = opt.limits.n() ? opt.limits : motion_limits(robot);
  require(lim.n() == n, "limits: expected " + std::to_string(n) + " joints");
  out.options = opt;
  out.options.limits = lim;
  return lim;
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
  const Eigen::VectorXd& vmax = lim.velocity;
  const Eigen::VectorXd& amax = lim.acceleration;

  // 1–2. Dense IK along each segment and its nominal timing bounds.
  std::vector<Segment> segs;
  Eigen::VectorXd q = q_start;
  for (size_t w = 0; w + 1 < waypoints.size(); ++w) {
    Segment S;
    S.a = waypoints[w], S.b = waypoints[w + 1];
    S.L = (S.b - S.a).norm();
    if (S.L < 1e-12) continue;
    S.u = (S.b - S.a) / S.L;
    S.pts.push_back({0.0, q});
    double s = 0, h = std::min(opt.ds, S.L);
    while (s < S.L - 1e-12) {
      const double s1 = std::min(S.L, s + h);
      Eigen::VectorXd q1 = S.pts.back().q;
      const bool conv = track_pose(robot, locked, q1, S.a + s1 * S.u, attitude, opt.ik_tolerance);
      const double step = (q1 - S.pts.back().q).cwiseAbs().maxCoeff();
      if (conv && step <= opt.max_joint_step) {
        S.pts.push_back({s1, q1});
        s = s1;
        h = std::min(opt.ds, h * 2);
      } else if (h > opt.ds * 1e-4) {
        h *= 0.5;
      } else {
        std::ostringstream m;
        m << "trajectory: segment " << w + 1 << " cannot be followed on one IK branch at "
          << s << " m of " << S.L << " m (" << (conv ? "joint jump: near a singularity"
                                                     : "no IK solution within the joint limits")
          << ")";
        out.message = m.str();
        return out;  // no partial trajectory
      }
    }
    out.dense_points += static_cast<int>(S.pts.size());
    Eigen::VectorXd d1 = Eigen::VectorXd::Zero(n), d2 = Eigen::VectorXd::Zero(n);
    for (size_t k = 1; k < S.pts.size(); ++k) {
      const double dsk = S.pts[k].s - S.pts[k - 1].s;
      const Eigen::VectorXd g = (S.pts[k].q - S.pts[k - 1].q) / dsk;
      d1 = d1.cwiseMax(g.cwiseAbs());
      if (k + 1 < S.pts.size()) {
        const double ds2 = S.pts[k + 1].s - S.pts[k].s;
        const Eigen::VectorXd g2 = (S.pts[k + 1].q - S.pts[k].q) / ds2;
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
    S.v = v, S.acc = acc;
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
  std::vector<RampProfile> prof(segs.size());
  size_t k = 0, k_seg = SIZE_MAX;  // the dense point before the last sample, in segment k_seg
  const std::string refusal = sample_within_limits(
      robot, locked, q_start(locked), lim, opt, slow,
      [&](size_t sg, double c) {
        const Segment& S = segs[sg];
        prof[sg] = RampProfile::plan(0, 0, S.L, S.v / c, S.acc / (c * c));
        return prof[sg].duration();
      },
      [&](size_t sg, double t, bool last) -> Eigen::VectorXd {
        const Segment& S = segs[sg];
        if (sg != k_seg || t == 0) k = 0, k_seg = sg;
        double sv, sd, sa;
        prof[sg].at(t, sv, sd, sa);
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
  // The straight joint-space segments (zero-length ones dropped), each one synchronised
  // rest-to-rest move: the samples stay on the segments the planner certified.
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> segs;  // start, delta
  for (size_t k = 0; k + 1 < path.size(); ++k)
    if ((path[k + 1] - path[k]).cwiseAbs().maxCoeff() > 0) segs.emplace_back(path[k], path[k + 1] - path[k]);
  if (segs.empty()) {
    out.t.push_back(0.0);
    out.q.push_back(path[0]);
    out.qd.assign(1, Eigen::VectorXd::Zero(n));
    out.qdd.assign(1, Eigen::VectorXd::Zero(n));
    out.tau.assign(1, Eigen::VectorXd::Zero(n));
    out.segment.push_back(0);
  } else {
    std::vector<double> slow(segs.size(), 1.0);
    std::vector<SyncedMove> moves(segs.size());
    Eigen::VectorXd dq, ddq;
    out.message = sample_within_limits(
        robot, locked, path[0](locked), lim, opt, slow,
        [&](size_t sg, double c) {
          moves[sg] = SyncedMove(segs[sg].first, segs[sg].second, lim.velocity / c, lim.acceleration / (c * c));
          return moves[sg].duration();
        },
        [&](size_t sg, double t, bool last) -> Eigen::VectorXd {
          if (last) return segs[sg].first + segs[sg].second;
          Eigen::VectorXd q;
          moves[sg].at(t, q, dq, ddq);
          return q;
        },
        out);
  }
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
