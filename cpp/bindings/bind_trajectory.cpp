// Joint trajectory of the locked arm along a Cartesian path.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "freeswing/trajectory/trajectory.hpp"
#include "bindings.hpp"

namespace freeswing::py {
LimitOverrides limit_overrides(const pyb::object& obj, int n);  // bind_dynamics.cpp
Eigen::Vector3d gravity_vec(const pyb::handle& g);               // bind_dynamics.cpp
}

using namespace freeswing;
using namespace freeswing::py;

namespace {
Eigen::MatrixXd stack(const std::vector<Eigen::VectorXd>& v, int n) {
  Eigen::MatrixXd M(v.size(), n);
  for (size_t i = 0; i < v.size(); ++i) M.row(i) = v[i].transpose();
  return M;
}
}  // namespace

void bind_trajectory(pybind11::module_& m) {
  m.def(
      "joint_trajectory",
      [](const Robot& r, const pyb::object& failed_joint, const Eigen::VectorXd& q_start,
         const pyb::object& waypoints, const pyb::object& attitude, double ds, double dt,
         double max_joint_step, double path_tolerance, const pyb::object& limits, const pyb::object& gravity) {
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
        TrajectoryOptions o;
        o.ds = ds;
        o.dt = dt;
        o.max_joint_step = max_joint_step;
        o.path_tolerance = path_tolerance;
        o.limits = motion_limits(r, limit_overrides(limits, r.n()));
        o.gravity = gravity_vec(gravity);
        Trajectory T;
        {
          pyb::gil_scoped_release nogil;
          T = joint_trajectory(r, joint, q_start, wp, R, o);
        }
        pyb::dict d;
        d["ok"] = T.ok;
        d["message"] = T.message;
        d["t"] = Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(T.t.data(), T.t.size()));
        d["q"] = stack(T.q, r.n());
        d["qd"] = stack(T.qd, r.n());
        d["qdd"] = stack(T.qdd, r.n());
        d["tau"] = stack(T.tau, r.n());
        d["max_torque_ratio"] = T.max_torque_ratio;
        d["peak_torque"] = T.peak_torque;
        d["slowdowns"] = T.slowdowns;
        d["max_velocity"] = o.limits.velocity;
        d["max_acceleration"] = o.limits.acceleration;
        d["max_torque"] = o.limits.torque;
        d["segment"] = T.segment;
        d["duration_s"] = T.duration;
        d["max_path_error_m"] = T.max_path_error;
        d["max_attitude_error_rad"] = T.max_attitude_error;
        d["max_velocity_ratio"] = T.max_velocity_ratio;
        d["max_acceleration_ratio"] = T.max_acceleration_ratio;
        d["dense_points"] = T.dense_points;
        d["path_tolerance_m"] = path_tolerance;
        return d;
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("q_start"), pyb::arg("waypoints"),
      pyb::arg("attitude") = pyb::none(), pyb::arg("ds") = TrajectoryOptions{}.ds,
      pyb::arg("dt") = TrajectoryOptions{}.dt,
      pyb::arg("max_joint_step") = TrajectoryOptions{}.max_joint_step,
      pyb::arg("path_tolerance") = TrajectoryOptions{}.path_tolerance, pyb::arg("limits") = pyb::none(),
      pyb::arg("gravity") = pyb::none(),
      "Joint trajectory of the arm with `failed_joint` locked at q_start's angle, following the "
      "straight segments between waypoints (M, 3) at a fixed attitude (default: that of q_start), "
      "one continuous IK branch, each segment timed rest-to-rest within the joint speed, "
      "acceleration and (where the robot file gives them) torque limits, checked on the samples "
      "by central differences and inverse dynamics (gravity: None = orbit, or a base-frame "
      "3-vector); limits: scenario-style overrides {max_velocity_deg_s, max_acceleration_deg_s2}. "
      "Returns a dict (t, q, qd, qdd, tau, checks); ok=False with a message when the path cannot be "
      "followed or a limit cannot be met.");
}
