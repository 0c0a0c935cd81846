// freeswing._core: ik_locked, ik_locked_batch (every IK solution with the failed joint locked).
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <memory>

#include "arrays.hpp"
#include "freeswing/core/indices.hpp"
#include "freeswing/ik/ik.hpp"
#include "bindings.hpp"
#include "typed.hpp"

namespace freeswing::py {
JointMask parse_locked(const Robot& r, const pyb::handle& obj, const std::string& arg);
}

using namespace freeswing;
using namespace freeswing::py;

namespace {

// ik_locked and ik_locked_batch: the same arguments around their two inputs (the locked angle or
// angles, the pose or poses), with IkOptions' defaults.
template <class F>
void def_locked_ik(pyb::module_& m, const char* name, F&& f, const char* angle, const char* pose, const char* doc) {
  const IkOptions d;
  m.def(name, std::forward<F>(f), pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg(angle), pyb::arg(pose),
        pyb::kw_only(), pyb::arg("method") = "auto", pyb::arg("all_turns") = d.all_turns,
        pyb::arg("sweep_samples") = d.sweep_samples, pyb::arg("multistart_seeds") = d.multistart_seeds,
        pyb::arg("continuum_samples") = d.continuum_samples, pyb::arg("full") = false, doc);
}

IkOptions options(const std::string& method, bool all_turns, const pyb::handle& sweep_samples_arg,
                  const pyb::handle& multistart_seeds_arg, const pyb::handle& continuum_samples_arg) {
  // The ranges ik_locked.cpp requires, checked on the Python value (10**12 is no TypeError).
  const int sweep_samples = int_arg(sweep_samples_arg, "sweep_samples", 8, 100000);
  const int multistart_seeds = int_arg(multistart_seeds_arg, "multistart_seeds", 1, 1000000);
  const int continuum_samples = int_arg(continuum_samples_arg, "continuum_samples", 2, 100000);
  IkOptions o;
  if (method == "auto") o.method = IkMethod::Auto;
  else if (method == "closed_form") o.method = IkMethod::ClosedForm;  // either closed form
  else if (method == "spherical_wrist") o.method = IkMethod::SphericalWrist;
  else if (method == "sweep" || method == "parallel_pair_sweep") o.method = IkMethod::Sweep;
  else if (method == "multistart") o.method = IkMethod::MultiStart;
  else if (method == "end_pair_sweep") o.method = IkMethod::EndPairSweep;
  else if (method == "general_6r") o.method = IkMethod::General6R;
  else throw InputError("method: expected 'auto', 'closed_form', 'spherical_wrist', "
                        "'general_6r', 'parallel_pair_sweep', 'end_pair_sweep' or "
                        "'multistart', got '" + method + "'");
  o.all_turns = all_turns;
  o.sweep_samples = sweep_samples;
  o.multistart_seeds = multistart_seeds;
  o.continuum_samples = continuum_samples;
  return o;
}

// A few plans per thread, keyed by everything they are built from (the robot's kinematics and
// limits, the lock, the options): repeated calls at one lock angle (a loop over poses) skip the
// plan's construction. The key is compared in full, so a new Robot at a reused address can
// never hit a stale plan.
class PlanCache {
 public:
  LockedIk& get(const Robot& r, int joint, double angle, const IkOptions& o) {
    key_.clear();
    key_.push_back(r.n());
    key_.push_back(joint);
    key_.push_back(angle);
    key_.push_back(static_cast<double>(o.method) + 16 * o.all_turns);
    key_.push_back(o.sweep_samples);
    key_.push_back(o.sweep_formulations);
    key_.push_back(o.multistart_seeds);
    key_.push_back(o.continuum_samples);
    key_.push_back(o.tolerance);
    push(r.base());
    for (int i = 0; i < r.n(); ++i) {
      push(r.after(i));
      key_.push_back(r.joints()[i].lower);
      key_.push_back(r.joints()[i].upper);
    }
    for (Entry& e : entries_)
      if (e.plan && e.key == key_) {
        e.used = ++clock_;
        return *e.plan;
      }
    Entry* slot = &entries_[0];
    for (Entry& e : entries_)
      if (e.used < slot->used) slot = &e;
    slot->plan.reset();  // constructing may throw: never leave a plan under a wrong key
    slot->plan = std::make_unique<LockedIk>(r, joint, angle, o);
    slot->key = key_;
    slot->used = ++clock_;
    return *slot->plan;
  }

 private:
  void push(const Eigen::Isometry3d& T) {
    const double* d = T.matrix().data();
    key_.insert(key_.end(), d, d + 12);
  }
  struct Entry {
    std::vector<double> key;
    std::unique_ptr<LockedIk> plan;
    std::uint64_t used = 0;
  };
  std::array<Entry, 4> entries_;
  std::vector<double> key_;
  std::uint64_t clock_ = 0;
};

LockedIk& cached_plan(const Robot& r, int joint, double angle, const IkOptions& o) {
  thread_local PlanCache cache;
  return cache.get(r, joint, angle, o);
}

// The typed results of full=True.
struct PyIkResult {
  DArray q;
  std::string method;
  bool complete = false, continuum = false;
};
struct PyIkBatchResult {
  DArray q;
  pyb::array_t<std::int64_t> index;
  std::vector<std::string> method;
  pyb::array_t<bool> complete, continuum;
};

// fs.LockedIk: a prepared locked arm for hot loops. One positional argument per call, no
// keyword parsing, no option or joint conversion, no plan-cache key: the plan and the row
// buffer live in the object. Not shared between threads (the plan's scratch is per object).
struct PyLockedIk {
  PyLockedIk(const Robot& r, int joint, double angle, const IkOptions& o)
      : plan(r, joint, angle, o), n(r.n()) {}
  LockedIk plan;
  int n;
  std::vector<double> q;
};

}  // namespace

namespace freeswing::py {

Frame to_frame(const double* T, const std::string& arg) {
  Frame F;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) F.R(i, j) = T[4 * i + j];
    F.p(i) = T[4 * i + 3];
  }
  // Messages are built only on failure: this runs once per solve.
  for (int k = 0; k < 16; ++k)
    if (!std::isfinite(T[k])) throw InputError(arg + ": contains NaN or Inf");
  if (!(std::abs(T[12]) < 1e-9 && std::abs(T[13]) < 1e-9 && std::abs(T[14]) < 1e-9 &&
        std::abs(T[15] - 1) < 1e-9))
    throw InputError(arg + ": the last row of a homogeneous transform must be [0, 0, 0, 1]");
  check_pose(F, arg);
  return F;
}

Frame pose_arg(const pyb::handle& obj, const std::string& arg) {
  using CArray = pyb::array_t<double, pyb::array::c_style>;
  if (CArray::check_(obj)) {  // already float64, C order: read in place
    const auto a = pyb::reinterpret_borrow<CArray>(obj);
    if (a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) return to_frame(a.data(), arg);
  }
  DArray T = as_darray(obj, arg);
  require(T.ndim() == 2 && T.shape(0) == 4 && T.shape(1) == 4,
          arg + ": expected a (4, 4) homogeneous transform");
  return to_frame(T.data(), arg);
}

}  // namespace freeswing::py

void bind_ik(pybind11::module_& m) {
  auto ik_result = pyb::class_<PyIkResult>(m, "IkResult",
                                           "Every solution of one locked-joint IK solve, with what the method "
                                           "proves about them.");
  readonly(ik_result, FS_FIELD(PyIkResult, q, "(M, n) solutions (rad), sorted; the locked joint at its angle."),
           FS_FIELD(PyIkResult, method,
                    "The decomposition used: 'three_parallel', 'spherical_wrist', "
                    "'parallel_pair_sweep' or 'multistart'."),
           FS_FIELD(PyIkResult, complete, "True when the method proves that no solution was missed."),
           FS_FIELD(PyIkResult, continuum,
                    "True when the locked arm has a self-motion manifold at this pose: "
                    "q is then a parameterised sample of one family."));
  ik_result
      .def("__len__", [](const PyIkResult& r) { return r.q.shape(0); })
      .def("to_dict", [](const pyb::object& self) { return fields_dict(self); },
           "The fields as a dict (q, method, complete, continuum, ...).")
      .def("__repr__", [](const PyIkResult& r) {
        return "<IkResult " + std::to_string(r.q.shape(0)) + " solutions, method='" + r.method +
               "', complete=" + (r.complete ? "True" : "False") +
               ", continuum=" + (r.continuum ? "True" : "False") + ">";
      });
  auto ik_batch = pyb::class_<PyIkBatchResult>(m, "IkBatchResult",
                                                "Solutions of a batched locked-joint IK solve, with per-input "
                                                "method, completeness and continuum flags.");
  readonly(ik_batch, FS_FIELD(PyIkBatchResult, q, "(M, n) solutions of every input, grouped by input in input order."),
           FS_FIELD(PyIkBatchResult, index, "(M,) the input of each solution."),
           FS_FIELD(PyIkBatchResult, method, "Per input: the decomposition used."),
           FS_FIELD(PyIkBatchResult, complete, "(N,) bool per input: the method proves no solution was missed."),
           FS_FIELD(PyIkBatchResult, continuum, "(N,) bool per input: a self-motion manifold, sampled."));
  ik_batch
      .def("to_dict", [](const pyb::object& self) { return fields_dict(self); },
           "The fields as a dict (q, method, complete, continuum, ...).")
      .def("__repr__", [](const PyIkBatchResult& r) {
        return "<IkBatchResult " + std::to_string(r.q.shape(0)) + " solutions of " +
               std::to_string(r.complete.shape(0)) + " inputs>";
      });

  def_locked_ik(
      m, "ik_locked",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& locked_angle_arg,
         const pyb::object& pose, const std::string& method, bool all_turns, const pyb::object& sweep_samples,
         const pyb::object& multistart_seeds, const pyb::object& continuum_samples, bool full) -> pyb::object {
        int j = -1;
        if (PyLong_CheckExact(failed_joint.ptr())) {  // the common case, without conversions
          const long k = PyLong_AsLong(failed_joint.ptr());
          if (k >= 1 && k <= r.n()) j = static_cast<int>(k - 1);
        }
        if (j < 0) j = one_joint(r, failed_joint);
        const double locked_angle = num_arg(locked_angle_arg, "locked_angle");
        static const std::string kPose = "pose";
        const Frame F = pose_arg(pose, kPose);
        const IkOptions o =
            options(method, all_turns, sweep_samples, multistart_seeds, continuum_samples);
        LockedIk& plan = cached_plan(r, j, locked_angle, o);
        thread_local std::vector<double> q;
        q.clear();
        int M;
        if (ik_method_is_closed_form(plan.method())) {  // microseconds: keep the GIL
          M = plan.solve_append(F, q);
        } else {
          pyb::gil_scoped_release nogil;
          M = plan.solve_append(F, q);
        }
        DArray out = new_array({M, r.n()});
        std::copy(q.begin(), q.end(), out.mutable_data());
        if (!full) return std::move(out);
        const IkStatus st = plan.status();
        return pyb::cast(PyIkResult{out, ik_method_name(st.method), st.complete, st.continuum});
      },
      "locked_angle", "pose",
      "Every joint solution (M, n) reaching `pose` (4×4) with `failed_joint` (1-based number or "
      "'J2') locked at `locked_angle` (rad, within its limits). Rows are within the joint limits "
      "(all 2π copies where a range exceeds 360°, unless all_turns=False), sorted, reproduce the "
      "pose to 1e-10. M = 0 when the pose is unreachable. method: 'auto' (the decomposition "
      "found in the locked chain's axes: 'three_parallel' or 'spherical_wrist' closed forms, "
      "else 'parallel_pair_sweep', else 'multistart'), or forced ('closed_form' = either closed "
      "form). full=True returns an IkResult (q, method, complete, continuum) instead of q.");

  pyb::class_<PyLockedIk>(m, "LockedIk",
                          "The arm with one joint locked, prepared for many solves: "
                          "LockedIk(robot, failed_joint, locked_angle, *, method, all_turns, ...)"
                          " builds the plan once; solver(pose) returns every solution (M, n) like "
                          "ik_locked, at the kernel's cost (one positional 4x4 float64 argument, "
                          "no per-call option parsing).")
      .def(pyb::init([](const Robot& r, const pyb::object& failed_joint, const pyb::object& locked_angle,
                        const std::string& method, bool all_turns, const pyb::object& sweep_samples,
                        const pyb::object& multistart_seeds, const pyb::object& continuum_samples) {
             return std::make_unique<PyLockedIk>(
                 r, one_joint(r, failed_joint), num_arg(locked_angle, "locked_angle"),
                 options(method, all_turns, sweep_samples, multistart_seeds, continuum_samples));
           }),
           pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("locked_angle"), pyb::kw_only(),
           pyb::arg("method") = "auto", pyb::arg("all_turns") = true,
           pyb::arg("sweep_samples") = 120, pyb::arg("multistart_seeds") = 400,
           pyb::arg("continuum_samples") = 36)
      .def(
          "__call__",
          [](PyLockedIk& s, const pyb::handle& pose) -> pyb::object {
            static const std::string kPose = "pose";
            const Frame F = pose_arg(pose, kPose);
            s.q.clear();
            int M;
            if (ik_method_is_closed_form(s.plan.method())) {  // microseconds: keep the GIL
              M = s.plan.solve_append(F, s.q);
            } else {
              pyb::gil_scoped_release nogil;
              M = s.plan.solve_append(F, s.q);
            }
            DArray out(std::vector<pyb::ssize_t>{M, s.n});
            std::copy(s.q.begin(), s.q.end(), out.mutable_data());
            return std::move(out);
          },
          pyb::arg("pose"),
          "Every solution (M, n) for `pose` (4x4; a C-ordered float64 array is read in place), "
          "as ik_locked(robot, failed_joint, locked_angle, pose) with this object's options.")
      .def_property_readonly("method", [](const PyLockedIk& s) {
             return std::string(ik_method_name(s.plan.method()));
           }, "The decomposition of this locked arm (as ik_method).")
      .def_property_readonly("last_method", [](const PyLockedIk& s) {
             return std::string(ik_method_name(s.plan.status().method));
           }, "The method the last call used (a degenerate pose falls back).")
      .def_property_readonly("last_complete", [](const PyLockedIk& s) {
             return s.plan.status().complete;
           }, "True when the last call's method proved that no solution was missed.")
      .def_property_readonly("last_continuum", [](const PyLockedIk& s) {
             return s.plan.status().continuum;
           }, "True when the last call's pose lies on a self-motion manifold (q sampled).")
      .def("__repr__", [](const PyLockedIk& s) {
        const ReducedChain& c = s.plan.chain();
        return "<LockedIk J" + std::to_string(c.locked + 1) + " locked at " +
               std::to_string(c.locked_angle) + " rad, method='" +
               ik_method_name(s.plan.method()) + "'>";
      });

  def_locked_ik(
      m, "ik_locked_batch",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& locked_angles,
         const pyb::object& poses, const std::string& method, bool all_turns, const pyb::object& sweep_samples,
         const pyb::object& multistart_seeds, const pyb::object& continuum_samples, bool full) -> pyb::object {
        const int j = one_joint(r, failed_joint);
        DArray A = as_darray(locked_angles, "locked_angles");
        DArray P = as_darray(poses, "poses");
        require(P.ndim() == 3 && P.shape(1) == 4 && P.shape(2) == 4,
                "poses: expected shape (N, 4, 4)");
        const std::int64_t N = P.shape(0);
        require(A.ndim() == 0 || (A.ndim() == 1 && (A.shape(0) == N || A.shape(0) == 1)),
                "locked_angles: expected a scalar or shape (N,) matching poses");
        const IkOptions o =
            options(method, all_turns, sweep_samples, multistart_seeds, continuum_samples);
        // The per-input buffers and at least one solution row per input, before allocating.
        check_alloc_bytes(static_cast<double>(N) * (sizeof(Frame) + 8.0 * (2 + r.n()) + 16.0),
                          "poses: " + std::to_string(N) + " poses");
        std::vector<double> ang(N);
        const bool scalar = A.ndim() == 0 || A.shape(0) == 1;
        for (std::int64_t k = 0; k < N; ++k) ang[k] = A.data()[scalar ? 0 : k];
        std::vector<Frame> F(N);
        for (std::int64_t k = 0; k < N; ++k)
          F[k] = to_frame(P.data() + 16 * k, "poses[" + std::to_string(k) + "]");
        IkBatch B;
        {
          pyb::gil_scoped_release nogil;
          try {
            ik_locked_batch(r, j, ang.data(), F.data(), N, B, o);
          } catch (const std::bad_alloc&) {
            throw InputError("poses: the solutions of " + std::to_string(N) +
                             " poses do not fit in memory; pass the batch in parts");
          }
        }
        DArray q = new_array({B.size(), r.n()});
        std::copy(B.q.begin(), B.q.end(), q.mutable_data());
        pyb::array_t<std::int64_t> idx(B.size());
        std::copy(B.index.begin(), B.index.end(), idx.mutable_data());
        if (!full) return pyb::make_tuple(q, idx);
        PyIkBatchResult res{q, idx, {}, pyb::array_t<bool>(N), pyb::array_t<bool>(N)};
        res.method.reserve(N);
        for (std::int64_t k = 0; k < N; ++k) {
          res.method.emplace_back(ik_method_name(static_cast<IkMethod>(B.method[k])));
          res.complete.mutable_data()[k] = B.complete[k];
          res.continuum.mutable_data()[k] = B.continuum[k];
        }
        return pyb::cast(std::move(res));
      },
      "locked_angles", "poses",
      "Batched ik_locked over N (locked angle, pose) pairs, in parallel (OpenMP): locked_angles "
      "(N,) or a scalar, poses (N, 4, 4). Returns (solutions (M, n), index (M,)) where index[s] "
      "is the input of solution s; grouped by input in input order, thread-count independent. "
      "full=True returns an IkBatchResult (q, index, and per input method, complete, continuum).");

  m.def(
      "ik_method",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& locked_angle,
         const std::string& method) {
        LockedIk plan(r, one_joint(r, failed_joint), num_arg(locked_angle, "locked_angle"),
                      options(method, true, pyb::int_(120), pyb::int_(400), pyb::int_(36)));
        return std::string(ik_method_name(plan.method()));
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("locked_angle") = 0.0,
      pyb::arg("method") = "auto",
      "The method ik_locked picks for this failed joint and lock angle (and requested method): "
      "'three_parallel', 'spherical_wrist', 'general_6r', 'parallel_pair_sweep', "
      "'end_pair_sweep' or 'multistart'.");
}
