// freeswing._core: ik_locked, ik_locked_batch (every IK solution with the failed joint locked).
#include <pybind11/stl.h>

#include <cmath>

#include "arrays.hpp"
#include "freeswing/core/indices.hpp"
#include "freeswing/ik/ik.hpp"
#include "bindings.hpp"

namespace freeswing::py {
JointMask parse_locked(const Robot& r, const pyb::handle& obj, const std::string& arg);
}

using namespace freeswing;
using namespace freeswing::py;

namespace {

IkOptions options(const std::string& method, bool all_turns, int sweep_samples,
                  int multistart_seeds) {
  IkOptions o;
  if (method == "auto") o.method = IkMethod::Auto;
  else if (method == "closed_form") o.method = IkMethod::ClosedForm;
  else if (method == "sweep") o.method = IkMethod::Sweep;
  else if (method == "multistart") o.method = IkMethod::MultiStart;
  else throw InputError("method: expected 'auto', 'closed_form', 'sweep' or 'multistart', got '" +
                        method + "'");
  o.all_turns = all_turns;
  o.sweep_samples = sweep_samples;
  o.multistart_seeds = multistart_seeds;
  return o;
}

}  // namespace

namespace freeswing::py {

Frame to_frame(const double* T, const std::string& arg) {
  Frame F;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) F.R(i, j) = T[4 * i + j];
    F.p(i) = T[4 * i + 3];
  }
  for (int k = 0; k < 16; ++k)
    require(std::isfinite(T[k]), arg + ": contains NaN or Inf");
  require(std::abs(T[12]) < 1e-9 && std::abs(T[13]) < 1e-9 && std::abs(T[14]) < 1e-9 &&
              std::abs(T[15] - 1) < 1e-9,
          arg + ": the last row of a homogeneous transform must be [0, 0, 0, 1]");
  check_pose(F, arg);
  return F;
}

Frame pose_arg(const pyb::handle& obj, const std::string& arg) {
  DArray T = as_darray(obj, arg);
  require(T.ndim() == 2 && T.shape(0) == 4 && T.shape(1) == 4,
          arg + ": expected a (4, 4) homogeneous transform");
  return to_frame(T.data(), arg);
}

}  // namespace freeswing::py

void bind_ik(pybind11::module_& m) {
  m.def(
      "ik_locked",
      [](const Robot& r, const pyb::object& failed_joint, double locked_angle,
         const pyb::object& pose, const std::string& method, bool all_turns, int sweep_samples,
         int multistart_seeds) {
        const int j = one_joint(r, failed_joint);
        const Frame F = pose_arg(pose);
        const IkOptions o = options(method, all_turns, sweep_samples, multistart_seeds);
        IkSolutions S;
        {
          pyb::gil_scoped_release nogil;
          LockedIk plan(r, j, locked_angle, o);
          plan.solve(F, S);
        }
        DArray out = new_array({S.size(), r.n()});
        std::copy(S.q.begin(), S.q.end(), out.mutable_data());
        return out;
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("locked_angle"), pyb::arg("pose"),
      pyb::kw_only(), pyb::arg("method") = "auto", pyb::arg("all_turns") = true,
      pyb::arg("sweep_samples") = 120, pyb::arg("multistart_seeds") = 400,
      "Every joint solution (M, n) reaching `pose` (4×4) with `failed_joint` (1-based number or "
      "'J2') locked at `locked_angle` (rad, within its limits). Rows are within the joint limits "
      "(all 2π copies where a range exceeds 360°, unless all_turns=False), sorted, reproduce the "
      "pose to 1e-10. M = 0 when the pose is unreachable. method: 'auto' (closed form where "
      "three consecutive parallel axes remain, else the sweep, else multi-start), or forced.");

  m.def(
      "ik_locked_batch",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& locked_angles,
         const pyb::object& poses, const std::string& method, bool all_turns, int sweep_samples,
         int multistart_seeds) {
        const int j = one_joint(r, failed_joint);
        DArray A = as_darray(locked_angles, "locked_angles");
        DArray P = as_darray(poses, "poses");
        require(P.ndim() == 3 && P.shape(1) == 4 && P.shape(2) == 4,
                "poses: expected shape (N, 4, 4)");
        const std::int64_t N = P.shape(0);
        require(A.ndim() == 0 || (A.ndim() == 1 && (A.shape(0) == N || A.shape(0) == 1)),
                "locked_angles: expected a scalar or shape (N,) matching poses");
        const IkOptions o = options(method, all_turns, sweep_samples, multistart_seeds);
        std::vector<double> ang(N);
        const bool scalar = A.ndim() == 0 || A.shape(0) == 1;
        for (std::int64_t k = 0; k < N; ++k) ang[k] = A.data()[scalar ? 0 : k];
        std::vector<Frame> F(N);
        for (std::int64_t k = 0; k < N; ++k)
          F[k] = to_frame(P.data() + 16 * k, "poses[" + std::to_string(k) + "]");
        IkBatch B;
        {
          pyb::gil_scoped_release nogil;
          ik_locked_batch(r, j, ang.data(), F.data(), N, B, o);
        }
        DArray q = new_array({B.size(), r.n()});
        std::copy(B.q.begin(), B.q.end(), q.mutable_data());
        pyb::array_t<std::int64_t> idx(B.size());
        std::copy(B.index.begin(), B.index.end(), idx.mutable_data());
        return pyb::make_tuple(q, idx);
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("locked_angles"), pyb::arg("poses"),
      pyb::kw_only(), pyb::arg("method") = "auto", pyb::arg("all_turns") = true,
      pyb::arg("sweep_samples") = 120, pyb::arg("multistart_seeds") = 400,
      "Batched ik_locked over N (locked angle, pose) pairs, in parallel (OpenMP): locked_angles "
      "(N,) or a scalar, poses (N, 4, 4). Returns (solutions (M, n), index (M,)) where index[s] "
      "is the input of solution s; grouped by input in input order, thread-count independent.");

  m.def(
      "ik_method",
      [](const Robot& r, const pyb::object& failed_joint, double locked_angle) {
        LockedIk plan(r, one_joint(r, failed_joint), locked_angle);
        return std::string(ik_method_name(plan.method()));
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("locked_angle") = 0.0,
      "The method ik_locked picks for this failed joint: 'closed_form', 'sweep' or 'multistart'.");
}
