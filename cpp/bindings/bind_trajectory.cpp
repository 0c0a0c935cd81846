// Joint trajectory of the locked arm along a Cartesian path: options and result classes.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "freeswing/trajectory/trajectory.hpp"
#include "freeswing/trajectory/trajectory_json.hpp"
#include "typed.hpp"

using namespace freeswing;
using namespace freeswing::py;

namespace {

Eigen::MatrixXd stack(const std::vector<Eigen::VectorXd>& v, Eigen::Index n) {
  Eigen::MatrixXd M(v.size(), n);
  for (size_t i = 0; i < v.size(); ++i) M.row(i) = v[i].transpose();
  return M;
}

std::vector<Eigen::VectorXd> rows(const Eigen::MatrixXd& M) {
  std::vector<Eigen::VectorXd> v(M.rows());
  for (Eigen::Index i = 0; i < M.rows(); ++i) v[i] = M.row(i).transpose();
  return v;
}

Eigen::Index joints(const Trajectory& T) { return T.q.empty() ? 0 : T.q.front().size(); }

}  // namespace

void bind_trajectory(pybind11::module_& m) {
  auto opt = pyb::class_<TrajectoryOptions>(m, "TrajectoryOptions", "Options of the joint trajectory (m, rad, s).")
      .def_readwrite("ds", &TrajectoryOptions::ds, "m between dense IK points")
      .def_readwrite("max_joint_step", &TrajectoryOptions::max_joint_step, "rad per dense step, any joint")
      .def_readwrite("dt", &TrajectoryOptions::dt, "s, output sampling")
      .def_readwrite("limits", &TrajectoryOptions::limits, "empty (MotionLimits()): the robot's (motion_limits(robot))")
      .def_readwrite("gravity", &TrajectoryOptions::gravity, "m/s^2, base frame, for the torque check (zero in orbit)")
      .def_readwrite("limit_tolerance", &TrajectoryOptions::limit_tolerance, "relative: a ratio up to 1 + this counts as within")
      .def_readwrite("ik_tolerance", &TrajectoryOptions::ik_tolerance, "m and rad, Newton convergence")
      .def_readwrite("path_tolerance", &TrajectoryOptions::path_tolerance, "m, stated tolerance of FK vs the path")
      .def_property(
          "corners", [](const TrajectoryOptions& o) { return std::string(o.corners == Corners::blend ? "blend" : "stop"); },
          [](TrajectoryOptions& o, const std::string& v) {
            require(v == "stop" || v == "blend", "corners: must be 'stop' or 'blend', not '" + v + "'");
            o.corners = v == "blend" ? Corners::blend : Corners::stop;
          },
          "a joint-space path's corners: 'stop' (on the certified segments) or 'blend' (Bezier blends; certify the motion)")
      .def_readwrite("blend_fraction", &TrajectoryOptions::blend_fraction,
                     "(0, 1]: blend size, of half the shorter segment at the corner");
  typed_options<TrajectoryOptions>(opt, {"ds", "dt", "max_joint_step", "path_tolerance"});
  with_json<TrajectoryOptions>(opt);

  auto tr = pyb::class_<Trajectory>(m, "Trajectory", "A timed joint trajectory and its checks (rad, s).");
  readonly(tr, FS_FIELD(Trajectory, ok),
               FS_FIELD(Trajectory, message, "why not, when not ok"));
  tr.def_property_readonly(
          "t", [](const Trajectory& T) { return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(T.t.data(), T.t.size())); },
          "(T,) s")
      .def_property_readonly("q", [](const Trajectory& T) { return stack(T.q, joints(T)); }, "(T, n) rad")
      .def_property_readonly("qd", [](const Trajectory& T) { return stack(T.qd, joints(T)); }, "(T, n) rad/s")
      .def_property_readonly("qdd", [](const Trajectory& T) { return stack(T.qdd, joints(T)); }, "(T, n) rad/s^2")
      .def_property_readonly("tau", [](const Trajectory& T) { return stack(T.tau, joints(T)); },
                             "(T, n) N m, inverse dynamics (0 for the locked joint)");
  readonly(tr, FS_FIELD(Trajectory, segment, "(T,) flight of each sample: the pieces between rests (a straight run of waypoint segments)"),
               FS_FIELD(Trajectory, duration, "s"),
               FS_FIELD(Trajectory, max_path_error, "m, FK of the samples vs the segments"),
               FS_FIELD(Trajectory, max_attitude_error, "rad"),
               FS_FIELD(Trajectory, max_velocity_ratio, "max |qd| / v_max over samples and joints"),
               FS_FIELD(Trajectory, max_acceleration_ratio, "likewise for qdd"),
               FS_FIELD(Trajectory, max_torque_ratio, "max |tau| / tau_max over the joints with a torque limit (NaN: none)"),
               FS_FIELD(Trajectory, peak_torque, "N m per joint"),
               FS_FIELD(Trajectory, slowdowns, "resampling rounds needed to meet the limits"),
               FS_FIELD(Trajectory, dense_points),
               FS_FIELD(Trajectory, joint_path, "True: the timing of a joint-space path (joint_path_trajectory)"),
               FS_FIELD(Trajectory, time_law_duration, "s, the time-optimal laws' total before any slow-down of the samples"),
               FS_FIELD(Trajectory, lower_bound, "s, rest-to-rest lower bound of any timing of the written joint path"),
               FS_FIELD(Trajectory, corners_blended, "True: a joint-space path flown through blended corners (no rests)"));
  readonly_view(tr, "options", &Trajectory::options, "the options it was timed with (read-only)");
  typed(tr, {"ok", "duration", "t", "max_path_error", "max_velocity_ratio", "max_acceleration_ratio"});
  with_json<Trajectory>(tr);

  m.def(
      "joint_trajectory",
      [](const Robot& r, const pyb::object& failed_joint, const Eigen::VectorXd& q_start,
         const pyb::object& waypoints, const pyb::object& attitude, const pyb::object& options,
         const pyb::object& limits, const pyb::kwargs& kw) {
        const int joint = one_joint(r, failed_joint);
        DArray W = as_darray(waypoints, "waypoints");
        require(W.ndim() == 2 && W.shape(1) == 3, "waypoints: expected shape (M, 3)");
        std::vector<Eigen::Vector3d> wp(W.shape(0));
        for (pyb::ssize_t i = 0; i < W.shape(0); ++i) wp[i] = Eigen::Vector3d(W.at(i, 0), W.at(i, 1), W.at(i, 2));
        r.check_q(q_start, "q_start");
        Eigen::Matrix3d R = fk(r, q_start.data()).R;
        if (!attitude.is_none()) {
          DArray A = as_darray(attitude, "attitude");
          require(A.ndim() == 2 && A.shape(0) == 3 && A.shape(1) == 3, "attitude: expected a (3, 3) rotation");
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) R(i, j) = A.at(i, j);
        }
        TrajectoryOptions o = options_from<TrajectoryOptions>(options, kw, "joint_trajectory");
        if (!limits.is_none()) o.limits = limits_arg(r, limits);
        pyb::gil_scoped_release nogil;
        return joint_trajectory(r, joint, q_start, wp, R, o);
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("q_start"), pyb::arg("waypoints"),
      pyb::arg("attitude") = pyb::none(), pyb::arg("options") = pyb::none(), pyb::arg("limits") = pyb::none(),
      "Joint trajectory of the arm with `failed_joint` locked at q_start's angle, following the "
      "straight segments between waypoints (M, 3) at a fixed attitude (default: that of q_start), "
      "one continuous IK branch, each segment timed rest-to-rest within the joint speed, "
      "acceleration and (where the robot file gives them) torque limits, checked on the samples "
      "by central differences and inverse dynamics (options.gravity: zero = orbit). limits: a "
      "MotionLimits or scenario-style overrides {max_velocity_deg_s, max_acceleration_deg_s2} "
      "(None: options.limits, empty = the robot's). options: a TrajectoryOptions; keywords override "
      "its fields (ds, dt, max_joint_step, path_tolerance, gravity, ...). Returns a Trajectory; "
      "ok=False with a message when the path cannot be followed or a limit cannot be met.");

  m.def(
      "joint_path_trajectory",
      [](const Robot& r, const pyb::object& failed_joint, const Eigen::MatrixXd& path, const Eigen::Vector3d& goal,
         const Eigen::Matrix3d& attitude, const pyb::object& options, const pyb::object& limits,
         const pyb::kwargs& kw) {
        const int joint = one_joint(r, failed_joint);
        require(path.cols() == r.n() && path.rows() >= 1, "joint_path: expected shape (K, " + std::to_string(r.n()) + ")");
        TrajectoryOptions o = options_from<TrajectoryOptions>(options, kw, "joint_path_trajectory");
        if (!limits.is_none()) o.limits = limits_arg(r, limits);
        const std::vector<Eigen::VectorXd> P = rows(path);
        pyb::gil_scoped_release nogil;
        return joint_path_trajectory(r, joint, P, goal, attitude, o);
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("joint_path"), pyb::arg("goal"), pyb::arg("attitude"),
      pyb::arg("options") = pyb::none(), pyb::arg("limits") = pyb::none(),
      "The joint trajectory of a joint-space planner's path (K, n) rad (PlanResult.joint_path; "
      "`failed_joint` fixed): each straight joint-space segment one synchronised rest-to-rest move "
      "within the joint speed and acceleration limits, sampled every options.dt and checked like "
      "joint_trajectory (central differences, torque); the samples lie on the path's segments. "
      "max_path_error / max_attitude_error: the last sample's pose vs (goal, attitude), within "
      "path_tolerance for ok. Returns a Trajectory.");

  m.def(
      "track_pose",
      [](const Robot& r, const pyb::object& locked_joint, const Eigen::VectorXd& q, const pyb::object& pose,
         double tol, int iters) -> pyb::object {
        const int k = one_joint(r, locked_joint);
        r.check_q(q, "q");
        const Frame F = pose_arg(pose, "pose");
        require(std::isfinite(tol) && tol > 0, "tol: must be > 0");
        require(iters > 0, "iters: must be > 0");
        Eigen::VectorXd x = q;
        if (!track_pose(r, k, x, F.p, F.R, tol, iters)) return pyb::none();
        return pyb::cast(x);
      },
      pyb::arg("robot"), pyb::arg("locked_joint"), pyb::arg("q"), pyb::arg("pose"), pyb::arg("tol") = 1e-12,
      pyb::arg("iters") = 30,
      "Newton's method on the healthy joints from q (the locked joint stays at q's value) toward the "
      "(4, 4) pose, the solve the treatment uses to re-solve its final configuration at the angle the "
      "brake caught. Returns the configuration (rad), or None if it does not converge to tol within "
      "iters or leaves the joint limits.");
}
