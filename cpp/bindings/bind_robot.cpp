// freeswing._core: InputError, Robot (loaders, fk, positions, jacobian, mass_matrix),
// degraded_indices, thread control.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <climits>
#include <optional>

#include "arrays.hpp"
#include "freeswing/core/arm_scale.hpp"
#include "freeswing/core/batch.hpp"
#include "freeswing/core/caps.hpp"
#include "freeswing/core/parallel.hpp"
#include "freeswing/core/units.hpp"
#include "bindings.hpp"
#include "typed.hpp"

namespace freeswing::py {

namespace {

// Failed/locked joint(s): None, an int (1-based), a name ("J2"), or a list of those.
JointMask locked_mask(const Robot& r, const pyb::handle& obj, const std::string& arg) {
  if (obj.is_none()) return 0;
  auto one = [&](const pyb::handle& h) -> int {
    if (pyb::isinstance<pyb::bool_>(h)) throw InputError(arg + ": expected a joint number or name");
    if (pyb::isinstance<pyb::int_>(h)) {
      long long v = 0;
      try {
        v = h.cast<long long>();
      } catch (const std::exception&) {  // beyond 64 bits
        throw InputError(arg + ": joint number out of range 1.." + std::to_string(r.n()));
      }
      require(v >= 1 && v <= r.n(), arg + ": joint number " + std::to_string(v) + " is out of range 1.." +
                                        std::to_string(r.n()) + " (J1..J" + std::to_string(r.n()) + ")");
      return r.joint_index(static_cast<int>(v), arg);
    }
    if (pyb::isinstance<pyb::str>(h)) return r.joint_index(h.cast<std::string>(), arg);
    if (pyb::hasattr(h, "__index__")) {
      long long v = 0;
      try {
        v = h.attr("__index__")().cast<long long>();
      } catch (const std::exception&) {  // e.g. a numpy array of several numbers
        throw InputError(arg + ": expected one joint number (1-based) or a name like 'J2'");
      }
      require(v >= 1 && v <= r.n(), arg + ": joint number " + std::to_string(v) + " is out of range 1.." +
                                        std::to_string(r.n()));
      return r.joint_index(static_cast<int>(v), arg);
    }
    throw InputError(arg + ": expected a joint number (1-based) or a name like 'J2'");
  };
  if (pyb::isinstance<pyb::list>(obj) || pyb::isinstance<pyb::tuple>(obj)) {
    JointMask m = 0;
    for (auto h : obj) m |= 1u << one(h);
    return m;
  }
  return 1u << one(obj);
}

// degraded_indices' result: three same-shaped arrays, (N,) or 0-d for one (n,) configuration,
// named as a map's layers and read by ikpi() / ikpi_ranges().
struct IndexArrays {
  DArray manipulability, condition_number, min_singular_value;
};

// A kinematics function of one configuration (n,) or of a batch (N, n): the rows checked against
// the robot (`arg` names them), an output of `shape` per row ((N, shape...) for a batch), filled
// by f(rows, N, out) without the GIL.
template <class F>
DArray per_configuration(const Robot& r, const pyb::object& q, const char* arg, std::vector<pyb::ssize_t> shape, F f) {
  Batch b = as_batch(q, r.n(), arg);
  check_batch(r, b.data(), b.N, arg);
  if (!b.single) shape.insert(shape.begin(), b.N);
  DArray out = new_array(shape);
  {
    pyb::gil_scoped_release nogil;
    f(b.data(), b.N, out.mutable_data());
  }
  return out;
}

// One configuration (n,) checked against the robot; a batch is refused naming `what`.
Batch one_configuration(const Robot& r, const pyb::object& q, const std::string& what) {
  Batch b = as_batch(q, r.n(), "q");
  require(b.single, "q: " + what + " takes one configuration of shape (n,)");
  check_batch(r, b.data(), 1, "q");
  return b;
}

}  // namespace

JointMask parse_locked(const Robot& r, const pyb::handle& obj, const std::string& arg) {
  return locked_mask(r, obj, arg);
}

int one_joint(const Robot& r, const pyb::handle& obj, const std::string& arg) {
  require(!obj.is_none(), arg + ": a joint is required (J1..J" + std::to_string(r.n()) + " or a number)");
  require(!(pyb::isinstance<pyb::list>(obj) || pyb::isinstance<pyb::tuple>(obj)),
          arg + ": expected one joint, not a list");
  return __builtin_ctz(locked_mask(r, obj, arg));
}

Eigen::Vector3d gravity_vec(const pyb::handle& g) {
  if (g.is_none()) return Eigen::Vector3d::Zero();
  DArray a = as_darray(g, "gravity");
  require(a.ndim() == 1 && a.shape(0) == 3, "gravity: expected a 3-vector in the base frame (m/s^2)");
  Eigen::Vector3d v(a.data()[0], a.data()[1], a.data()[2]);
  require(v.allFinite(), "gravity: must be finite");
  return v;
}

LimitOverrides limit_overrides(const pyb::handle& obj, int n, const std::string& arg) {
  LimitOverrides o;
  if (obj.is_none()) return o;
  require(pyb::isinstance<pyb::dict>(obj),
          arg + ": expected a dict with max_velocity_deg_s, max_acceleration_deg_s2 and/or brake_torque_nm");
  for (auto item : pyb::reinterpret_borrow<pyb::dict>(obj)) {
    const std::string k = item.first.cast<std::string>();
    const bool brake = k == "brake_torque_nm";  // N m, not degrees; 0 in a per-joint list: none for that joint
    std::vector<double>* out = k == "max_velocity_deg_s" ? &o.max_velocity
                               : k == "max_acceleration_deg_s2" ? &o.max_acceleration
                               : brake ? &o.brake_torque : nullptr;
    require(out != nullptr,
            arg + ": unknown key '" + k + "' (max_velocity_deg_s, max_acceleration_deg_s2, brake_torque_nm)");
    DArray a = as_darray(item.second, arg + "." + k);
    require(a.ndim() <= 1 && a.size() >= 1 && (a.size() == 1 || n <= 0 || a.size() == n),  // n <= 0: counted later
            arg + "." + k + ": expected one value or " + (n > 0 ? std::to_string(n) : std::string("one per joint")));
    for (pyb::ssize_t i = 0; i < a.size(); ++i) {
      const double x = a.data()[i];
      if (brake && a.size() > 1)
        require(std::isfinite(x) && x >= 0, arg + "." + k + ": must be >= 0 (0: no brake torque for that joint)");
      else
        require(std::isfinite(x) && x > 0, arg + "." + k + ": must be > 0");
      out->push_back(brake ? x : x * kRadPerDeg);
    }
  }
  return o;
}

MotionLimits limits_arg(const Robot& r, const pyb::handle& given, const std::string& arg) {
  const pyb::object obj = unwrap_view(pyb::reinterpret_borrow<pyb::object>(given));  // a result's limits too
  if (pyb::isinstance<MotionLimits>(obj)) {
    const MotionLimits L = obj.cast<MotionLimits>();
    require(L.n() == r.n() && L.acceleration.size() == r.n() && L.torque.size() == r.n(),
            arg + ": expected the limits of " + std::to_string(r.n()) + " joints");
    return L;
  }
  return motion_limits(r, limit_overrides(obj, r.n(), arg), arg);
}

}  // namespace freeswing::py

using namespace freeswing;
using namespace freeswing::py;

void bind_robot(pybind11::module_& m) {
  pyb::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  m.def("num_threads", &num_threads, "Threads used by the batched C++ loops.");
  m.def(
      "set_num_threads",
      [](const pyb::object& n) {
        // Checked here, not by pybind11's int caster: '4', 2.5 and 2**31 are InputErrors.
        if (!pyb::isinstance<pyb::int_>(n) || pyb::isinstance<pyb::bool_>(n))
          throw InputError("threads: expected an integer number of threads, got " +
                           std::string(pyb::str(pyb::type::of(n).attr("__name__"))) + " " +
                           std::string(pyb::repr(n)).substr(0, 40));
        int overflow = 0;
        long long k = PyLong_AsLongLongAndOverflow(n.ptr(), &overflow);
        if (overflow) k = overflow > 0 ? LLONG_MAX : -1;
        if (k > caps::kMaxThreads)
          throw InputError("threads: " + (overflow ? std::string("a number") : std::to_string(k)) +
                           " is above the maximum of " +
                           std::to_string(caps::kMaxThreads) + " threads");
        set_num_threads(k < 0 ? 0 : static_cast<int>(k));
      },
      pyb::arg("n"),
      "Set the threads of the batched C++ loops (n <= 0: all cores, at most CAPS['max_threads']; "
      "more is an InputError). Results do not depend on it.");

  pyb::class_<Robot>(m, "Robot", "A serial chain of revolute joints (C++ core).")
      .def_static(
          "from_file",
          [](const std::filesystem::path& path, const std::optional<std::string>& base_link,
             const std::optional<std::string>& tip_link) {
            return Robot::from_file(path.string(), {base_link.value_or(""), tip_link.value_or("")});
          },
          pyb::arg("path"), pyb::arg("base_link") = pyb::none(), pyb::arg("tip_link") = pyb::none(),
          "Load a robot from a YAML DH file (.yaml/.yml) or a URDF file (.urdf/.xml). For a URDF "
          "tree, base_link and tip_link select the chain (default: the root link, and the only "
          "leaf a chain of revolute joints ends at); side subtrees are lumped into the chain link "
          "that carries them.")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const std::string& source, const std::optional<std::string>& base_link,
             const std::optional<std::string>& tip_link) {
            return Robot::from_urdf_string(xml, source, {base_link.value_or(""), tip_link.value_or("")});
          },
          pyb::arg("xml"), pyb::arg("source") = "<string>", pyb::arg("base_link") = pyb::none(),
          pyb::arg("tip_link") = pyb::none())
      .def_property_readonly("source", &Robot::source, "The file the robot was loaded from.")
      .def_property_readonly("reach", &arm_reach,
                             "Reach (m): the sum of the distances between consecutive joint-frame "
                             "origins and the end-effector, an upper bound of the end-effector's "
                             "distance from J1's frame origin; the scale of the defaults "
                             "(docs/defaults.md).")
      .def_property_readonly("default_cell", [](const Robot& r) { return default_cell(arm_reach(r)); },
                             "Default cell side (m) of the lock-angle grid and the map: reach / 25, "
                             "two significant digits.")
      .def_property_readonly("link_labels", &Robot::link_labels,
                             "URDF link names: [0] the base link, [i] the child link of joint i "
                             "(empty for YAML robots).")
      .def_property_readonly("joint_continuous",
                             [](const Robot& r) {
                               std::vector<bool> v;
                               for (auto& j : r.joints()) v.push_back(j.continuous);
                               return v;
                             }, "True for joints without stops (URDF continuous).")
      .def_property_readonly(
          "collision",
          [](const Robot& r) {
            // Dicts on purpose: the URDF <collision> elements as written (type, size, mesh, link,
            // pose), the input the collision world is built from, drawn like its shapes.
            static const char* kinds[] = {"box", "cylinder", "sphere", "mesh"};
            pyb::list out;
            for (const auto& list : r.collision()) {
              pyb::list l;
              for (const auto& c : list) {
                pyb::dict d;
                d["type"] = kinds[static_cast<int>(c.type)];
                d["size"] = c.size;
                d["mesh"] = c.mesh;
                d["link"] = c.link;
                d["pose"] = Eigen::Matrix4d(c.pose.matrix());
                l.append(d);
              }
              out.append(l);
            }
            return out;
          },
          "URDF collision shapes per link: [0] the fixed base (pose in the base frame), [i] link i "
          "(pose in body frame i, see body_frames); lumped side links bring theirs. Each a dict "
          "type (box/cylinder/sphere/mesh), size (box x y z; cylinder radius length; sphere "
          "radius; mesh scale), mesh (file as written), link (URDF link), pose (4, 4).")
      .def_property_readonly("n", &Robot::n)
      .def_property_readonly("name", &Robot::name)
      .def_property_readonly("joint_names",
                             [](const Robot& r) {
                               std::vector<std::string> v;
                               for (auto& j : r.joints()) v.push_back(j.name);
                               return v;
                             })
      .def_property_readonly("joint_labels",
                             [](const Robot& r) {
                               std::vector<std::string> v;
                               for (auto& j : r.joints()) v.push_back(j.label.empty() ? j.name : j.label);
                               return v;
                             })
      .def_property_readonly("lower", &Robot::lower, "Lower joint limits (rad).")
      .def_property_readonly("upper", &Robot::upper, "Upper joint limits (rad).")
      .def_property_readonly("max_velocity",
                             [](const Robot& r) {
                               Eigen::VectorXd v(r.n());
                               for (int i = 0; i < r.n(); ++i) v(i) = r.joints()[i].max_velocity;
                               return v;
                             }, "Joint speed limits (rad/s, 0 = not given).")
      .def_property_readonly("max_acceleration",
                             [](const Robot& r) { return Eigen::VectorXd(motion_limits(r, {}, "limits").acceleration); },
                             "Joint acceleration limits the motions use (rad/s²): the robot file's, else the default "
                             "(the joint's speed limit / 2 s; a URDF gives none: docs/defaults.md). "
                             "max_acceleration_given says which.")
      .def_property_readonly("brake_torque",
                             [](const Robot& r) {
                               Eigen::VectorXd v(r.n());
                               for (int i = 0; i < r.n(); ++i) v(i) = r.joints()[i].brake_torque;
                               return v;
                             }, "The torque each joint's brake holds once engaged (N m, the YAML file's "
                                "brake_torque_nm; 0 = not given, not checked; URDF has none).")
      .def_property_readonly("max_acceleration_given",
                             [](const Robot& r) {
                               std::vector<bool> v;
                               for (auto& j : r.joints()) v.push_back(j.max_acceleration > 0);
                               return v;
                             }, "Per joint: True where the robot file gives the acceleration limit.")
      .def_property_readonly("link_masses",
                             [](const Robot& r) {
                               Eigen::VectorXd v(r.n());
                               for (int i = 0; i < r.n(); ++i) v(i) = r.links()[i].mass;
                               return v;
                             })
      .def("joint_index",
           [](const Robot& r, const pyb::object& j) { return one_joint(r, j, "joint"); },
           pyb::arg("joint"), "0-based index of a joint given as 1-based number or name.")
      .def(
          "fk",
          [](const Robot& r, const pyb::object& q) {
            return per_configuration(r, q, "q", {4, 4},
                                     [&](const double* Q, std::int64_t N, double* out) { fk_batch(r, Q, N, out); });
          },
          pyb::arg("q"), "End-effector pose: (n,) → (4, 4) or (N, n) → (N, 4, 4).")
      .def(
          "positions",
          [](const Robot& r, const pyb::object& q) {
            return per_configuration(r, q, "Q", {3},
                                     [&](const double* Q, std::int64_t N, double* out) { positions_batch(r, Q, N, out); });
          },
          pyb::arg("Q"), "End-effector positions: (N, n) → (N, 3).")
      .def(
          "jacobian",
          [](const Robot& r, const pyb::object& q) {
            return per_configuration(r, q, "q", {6, r.n()},
                                     [&](const double* Q, std::int64_t N, double* out) { jacobian_batch(r, Q, N, out); });
          },
          pyb::arg("q"), "Geometric Jacobian, base frame, rows [v; ω]: (6, n) or (N, 6, n).")
      .def(
          "joint_frames",
          [](const Robot& r, const pyb::object& q) {
            const int n = r.n();
            return per_configuration(r, q, "q", {n + 1, 4, 4}, [&](const double* Q, std::int64_t N, double* o) {
              std::vector<Frame> F(n + 1);
              for (std::int64_t k = 0; k < N; ++k) {
                joint_frames(r, Q + k * n, F.data());
                for (int i = 0; i <= n; ++i, o += 16) {
                  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> T(o);
                  T = F[i].matrix();
                }
              }
            });
          },
          pyb::arg("q"),
          "Frames 0..n: frame i < n has joint i+1's axis as z; frame n is the end-effector. "
          "(n,) → (n+1, 4, 4) or (N, n) → (N, n+1, 4, 4).")
      .def(
          "body_frames",
          [](const Robot& r, const pyb::object& q) {
            const Batch b = one_configuration(r, q, "body_frames");
            std::vector<Frame> F(r.n() + 1);
            joint_frames(r, b.data(), F.data());
            DArray out = new_array({r.n(), 4, 4});
            for (int i = 0; i < r.n(); ++i) {
              Eigen::Matrix4d T = F[i].matrix();
              T.topLeftCorner<3, 3>() *=
                  Eigen::AngleAxisd(b.data()[i], Eigen::Vector3d::UnitZ()).toRotationMatrix();
              Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(out.mutable_data() + 16 * i) =
                  T * r.body(i).matrix();
            }
            return out;
          },
          pyb::arg("q"), "Link body frames 1..n (where each link's COM and inertia are given).")
      .def_property_readonly("link_coms", [](const Robot& r) {
            Eigen::MatrixXd c(r.n(), 3);
            for (int i = 0; i < r.n(); ++i) c.row(i) = r.links()[i].com.transpose();
            return c; }, "Link COMs (n, 3) in their body frames (m).")
      .def_property_readonly("link_inertias", [](const Robot& r) {
            std::vector<Eigen::Matrix3d> v;
            for (int i = 0; i < r.n(); ++i) v.push_back(r.links()[i].inertia);
            return v; }, "Link inertias about their COMs in body axes (kg m^2).")
      .def(
          "fk_kdl",
          [](const Robot& r, const Eigen::VectorXd& q) {
            r.check_q(q, "q");
            return fk_kdl(r, q).matrix();
          },
          pyb::arg("q"), "End-effector pose from KDL's solver (reference implementation).")
      .def(
          "jacobian_kdl",
          [](const Robot& r, const Eigen::VectorXd& q) {
            r.check_q(q, "q");
            return jacobian_kdl(r, q);
          },
          pyb::arg("q"), "Jacobian from KDL's solver (reference implementation).")
      .def(
          "mass_matrix",
          [](const Robot& r, const pyb::object& q) {
            const Batch b = one_configuration(r, q, "mass_matrix");
            return mass_matrix(r, Eigen::Map<const Eigen::VectorXd>(b.data(), r.n()));
          },
          pyb::arg("q"), "Joint-space inertia matrix M(q) (n, n) from KDL::ChainDynParam.")
      .def("__repr__", [](const Robot& r) {
        return "<freeswing.Robot '" + r.name() + "' with " + std::to_string(r.n()) + " joints>";
      });

  m.def(
      "rotation_error",
      [](const Eigen::Matrix3d& R_target, const Eigen::Matrix3d& R) { return rotation_error(R_target, R); },
      pyb::arg("R_target"), pyb::arg("R"),
      "The rotation vector w (rad, base axes) with R_target = exp([w]x) R; |w| is the angle between them.");

  auto ia = pyb::class_<IndexArrays>(m, "IndexArrays",
                                     "The degraded indices of configurations (degraded_indices): three "
                                     "same-shaped arrays, (N,) or 0-d for one (n,) configuration.")
      .def_readonly("manipulability", &IndexArrays::manipulability, "w = sqrt(det(J J^T)), J without the locked column(s)")
      .def_readonly("condition_number", &IndexArrays::condition_number, "kappa = sigma_max / sigma_min")
      .def_readonly("min_singular_value", &IndexArrays::min_singular_value, "sigma_min");
  typed(ia);

  m.def(
      "degraded_indices",
      [](const Robot& r, const pyb::object& Q, const pyb::object& failed_joint,
         double characteristic_length) {
        require(std::isfinite(characteristic_length) && characteristic_length >= 0,
                "characteristic_length: must be a finite length >= 0 (0 = no scaling)");
        const JointMask mask = locked_mask(r, failed_joint, "failed_joint");
        Batch b = as_batch(Q, r.n(), "Q");
        check_batch(r, b.data(), b.N, "Q");
        std::vector<pyb::ssize_t> shape;
        if (!b.single) shape.push_back(b.N);
        DArray w(shape), k(shape), s(shape);
        {
          pyb::gil_scoped_release nogil;
          indices_batch(r, b.data(), b.N, mask, characteristic_length, w.mutable_data(),
                        k.mutable_data(), s.mutable_data());
        }
        return IndexArrays{w, k, s};
      },
      pyb::arg("robot"), pyb::arg("Q"), pyb::arg("failed_joint") = pyb::none(),
      pyb::arg("characteristic_length") = 0.0,
      "Degraded manipulability, condition number and minimum singular value of the Jacobian "
      "with the failed (locked) joint(s) removed. failed_joint: 1-based number, 'J2', a list, or "
      "None. Returns an IndexArrays of (N,) arrays (0-d for a single (n,) configuration); "
      "to_dict(): {index name: array}.");

  auto lim = pyb::class_<MotionLimits>(m, "MotionLimits",
                                       "Per-joint motion limits every commanded motion respects (rad/s, rad/s^2, "
                                       "N m; torque 0 = not given, not checked), with where each came from.")
      .def(pyb::init<>())
      .def_readwrite("velocity", &MotionLimits::velocity, "rad/s")
      .def_readwrite("acceleration", &MotionLimits::acceleration, "rad/s^2")
      .def_readwrite("torque", &MotionLimits::torque, "N m (0 = not given)")
      .def_readwrite("velocity_source", &MotionLimits::velocity_source, "file, scenario or default")
      .def_readwrite("acceleration_source", &MotionLimits::acceleration_source, "file, scenario or default")
      .def_readwrite("brake_torque", &MotionLimits::brake_torque,
                     "N m a braked joint's brake holds (0 = not given, not checked)")
      .def_readwrite("brake_torque_source", &MotionLimits::brake_torque_source, "file, scenario or '' (none)");
  typed(copyable<MotionLimits>(lim), {"velocity", "acceleration", "torque"});
  m.def(
      "motion_limits", [](const Robot& r, const pyb::object& limits) { return limits_arg(r, limits); },
      pyb::arg("robot"), pyb::arg("limits") = pyb::none(),
      "The robot's motion limits: its file's, else the defaults (docs/defaults.md), tightened by the "
      "scenario-style overrides {max_velocity_deg_s, max_acceleration_deg_s2, brake_torque_nm} (one value or one "
      "per joint).");
}
