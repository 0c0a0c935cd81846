#pragma once
// numpy ⇄ C++ helpers for batched calls: shape checks whose messages name the argument.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl/filesystem.h>  // str and os.PathLike arguments as std::filesystem::path

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/grid.hpp"
#include "freeswing/core/indices.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/robot.hpp"

namespace freeswing::py {

namespace pyb = pybind11;
using namespace pybind11::literals;
using DArray = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;

// `bytes` about to be allocated for `what`, checked against the default memory budget
// (caps::default_memory_budget: 2 GiB, or half the physical memory when that is less).
inline void check_alloc_bytes(double bytes, const std::string& what, const std::string& hint = "") {
  const double budget = caps::default_memory_budget();
  if (bytes <= budget) return;
  char b[160];
  std::snprintf(b, sizeof b, " needs %.3g GiB of memory, above the memory budget of %.3g GiB", bytes / (1 << 30),
                budget / (1 << 30));
  throw InputError(what + b + (hint.empty() ? std::string("; pass the batch in parts") : hint));
}

// Converts any array-like to a C-contiguous float64 array, or throws InputError naming arg.
inline DArray as_darray(const pyb::handle& obj, const std::string& arg) {
  // forcecast would drop an imaginary part silently: complex input is refused, as is None.
  if (obj.is_none()) throw InputError(arg + ": expected a numeric array, got None");
  if (PyComplex_Check(obj.ptr())) throw InputError(arg + ": complex numbers are not accepted");
  if (pyb::isinstance<pyb::array>(obj)) {
    const char kind = pyb::reinterpret_borrow<pyb::array>(obj).dtype().kind();
    if (kind == 'c') throw InputError(arg + ": complex arrays are not accepted (real numbers expected)");
    if (kind == 'O' || kind == 'U' || kind == 'S' || kind == 'V')
      throw InputError(arg + ": expected a numeric array");
  } else if (pyb::isinstance<pyb::sequence>(obj) && !pyb::isinstance<pyb::str>(obj)) {
    // A nested list: let numpy decide its dtype first, so complex entries are seen.
    pyb::object arr;
    try {
      arr = pyb::module_::import("numpy").attr("asarray")(obj);
    } catch (const pyb::error_already_set&) {  // ragged or not numbers
      throw InputError(arg + ": expected a numeric array");
    }
    return as_darray(arr, arg);
  }
  if (pyb::isinstance<pyb::array>(obj)) {
    // A copy (not float64, or not C-contiguous: a broadcast view, a transpose) is bounded by the
    // memory budget before numpy allocates it; numpy's own MemoryError is reported as such
    // (DArray::ensure swallowed it into "expected a numeric array").
    if (DArray::check_(obj)) return pyb::reinterpret_borrow<DArray>(obj);  // read in place
    const auto in = pyb::reinterpret_borrow<pyb::array>(obj);
    check_alloc_bytes(8.0 * static_cast<double>(in.size()), arg + ": a float64 C-ordered copy of it",
                      " (pass a C-contiguous float64 array: it is read in place)");
    try {
      pyb::object c = pyb::module_::import("numpy").attr("asarray")(obj, "dtype"_a = "float64", "order"_a = "C");
      return pyb::reinterpret_steal<DArray>(c.release());
    } catch (pyb::error_already_set& e) {
      if (e.matches(PyExc_MemoryError))
        throw InputError(arg + ": its float64 copy does not fit in memory (" + std::string(e.what()) + ")");
      throw InputError(arg + ": expected a numeric array");
    }
  }
  DArray a = DArray::ensure(obj);  // null (error cleared) when not convertible
  if (!a) throw InputError(arg + ": expected a numeric array");
  return a;
}

// A number argument (float, int, numpy scalar), else InputError naming it (not pybind11's
// TypeError "incompatible function arguments").
inline double num_arg(const pyb::handle& o, const std::string& arg) {
  if (PyFloat_CheckExact(o.ptr())) return PyFloat_AS_DOUBLE(o.ptr());
  if (!PyUnicode_Check(o.ptr()) && !PyBytes_Check(o.ptr()) && !o.is_none() && !PyBool_Check(o.ptr())) {
    const double x = PyFloat_AsDouble(o.ptr());
    if (!(x == -1.0 && PyErr_Occurred())) return x;
    PyErr_Clear();
  }
  throw InputError(arg + ": expected a number, got " + pyb::str(pyb::type::of(o).attr("__name__")).cast<std::string>() +
                   " " + pyb::repr(o).cast<std::string>().substr(0, 40));
}

// An integer argument in [lo, hi], else InputError naming it (a float, a string, or 10**12).
inline int int_arg(const pyb::handle& o, const std::string& arg, long long lo, long long hi) {
  long long k = 0;
  int overflow = 0;
  if (PyLong_Check(o.ptr()) && !PyBool_Check(o.ptr())) {
    k = PyLong_AsLongLongAndOverflow(o.ptr(), &overflow);
  } else if (!PyFloat_Check(o.ptr()) && PyIndex_Check(o.ptr())) {  // numpy integers
    pyb::object i = pyb::reinterpret_steal<pyb::object>(PyNumber_Index(o.ptr()));
    if (!i) PyErr_Clear();
    else k = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  } else {
    throw InputError(arg + ": expected an integer, got " + pyb::str(pyb::type::of(o).attr("__name__")).cast<std::string>() +
                     " " + pyb::repr(o).cast<std::string>().substr(0, 40));
  }
  if (overflow || k < lo || k > hi)
    throw InputError(arg + ": " + (overflow ? std::string("the value") : std::to_string(k)) + " is outside [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(k);
}

// A batch of configurations: (n,) → N = 1 and single = true, or (N, n).
struct Batch {
  DArray a;
  std::int64_t N = 0;
  bool single = false;
  const double* data() const { return a.data(); }
};

inline Batch as_batch(const pyb::handle& obj, int n, const std::string& arg) {
  Batch b;
  b.a = as_darray(obj, arg);
  if (b.a.ndim() == 1) {
    require(b.a.shape(0) == n, arg + ": expected " + std::to_string(n) +
                                   " joint angles, got shape (" + std::to_string(b.a.shape(0)) + ",)");
    b.N = 1;
    b.single = true;
  } else if (b.a.ndim() == 2) {
    require(b.a.shape(1) == n, arg + ": expected shape (N, " + std::to_string(n) + "), got (" +
                                   std::to_string(b.a.shape(0)) + ", " +
                                   std::to_string(b.a.shape(1)) + ")");
    b.N = b.a.shape(0);
  } else {
    throw InputError(arg + ": expected shape (" + std::to_string(n) + ",) or (N, " +
                     std::to_string(n) + "), got " + std::to_string(b.a.ndim()) + " dimensions");
  }
  return b;
}

// Joint argument(s): None, a 1-based int, a name ("J2") or a list → mask (bind_robot.cpp).
JointMask parse_locked(const Robot& r, const pyb::handle& obj, const std::string& arg);
// Exactly one joint (not None, not a list) → 0-based index (bind_robot.cpp).
int one_joint(const Robot& r, const pyb::handle& obj, const std::string& arg = "failed_joint");

// Gravity: None (orbit: zero) or a base-frame 3-vector (m/s^2) (bind_robot.cpp).
Eigen::Vector3d gravity_vec(const pyb::handle& g);

// Motion limits from a Python argument (bind_robot.cpp): None = the robot file's and the defaults;
// a MotionLimits (checked against the robot); or the scenario-style overrides
// {"max_velocity_deg_s": x | [n], "max_acceleration_deg_s2": x | [n]}.
MotionLimits limits_arg(const Robot& r, const pyb::handle& obj, const std::string& arg = "limits");
// (n <= 0: any count, checked against the robot by motion_limits.)
LimitOverrides limit_overrides(const pyb::handle& obj, int n, const std::string& arg = "limits");

// A (4, 4) homogeneous transform → Frame, checked (finite, orthonormal, last row) (bind_ik.cpp).
Frame pose_arg(const pyb::handle& obj, const std::string& arg = "pose");

// A per-cell layer (grid.size() values, C order) as an (nx, ny, nz) numpy array.
template <class T>
pyb::array_t<T> grid_array(const std::vector<T>& v, const GridSpec& g) {
  pyb::array_t<T> a({g.shape[0], g.shape[1], g.shape[2]});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A new float64 output array, its size checked against the memory budget first.
inline DArray new_array(std::vector<pyb::ssize_t> shape) {
  double n = 8;
  std::string dims;
  for (auto d : shape) n *= static_cast<double>(d), dims += (dims.empty() ? "" : ", ") + std::to_string(d);
  check_alloc_bytes(n, "the output array of shape (" + dims + ")");
  return DArray(shape);
}

}  // namespace freeswing::py
