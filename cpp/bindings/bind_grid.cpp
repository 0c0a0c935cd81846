// Grid specs and Monte Carlo sampling.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "freeswing/core/grid.hpp"
#include "freeswing/core/sampling.hpp"
#include "bindings.hpp"
#include "typed.hpp"

namespace freeswing::py {
JointMask parse_locked(const Robot& r, const pyb::handle& obj, const std::string& arg);
}

using namespace freeswing;
using namespace freeswing::py;

void bind_grid(pybind11::module_& m) {
  auto grid = pyb::class_<GridSpec>(m, "GridSpec", "Voxel grid geometry: origin (min corner, m), cell (m), shape.")
      .def(pyb::init([](const Eigen::Vector3d& origin, double cell, const Index3& shape) {
             GridSpec g;
             g.origin = origin;
             g.cell = cell;
             g.shape = shape;
             g.validate("grid");
             return g;
           }),
           pyb::arg("origin"), pyb::arg("cell"), pyb::arg("shape"))
      .def_static("covering", &GridSpec::covering, pyb::arg("lo"), pyb::arg("hi"), pyb::arg("cell"),
                  "The grid of cubes of side `cell` covering the box [lo, hi].")
      .def_readonly("origin", &GridSpec::origin)
      .def_readonly("cell", &GridSpec::cell)
      .def_readonly("shape", &GridSpec::shape)
      .def_property_readonly("size", &GridSpec::size)
      .def_property_readonly("max_corner", &GridSpec::max_corner, "m, the corner opposite the origin")
      .def("unflat", &GridSpec::unflat, pyb::arg("flat"), "A flat (C-order) cell index as (i, j, k).")

      .def("check_memory", &GridSpec::check_memory, pyb::arg("bytes_per_cell"), pyb::arg("cap_bytes"),
           pyb::arg("what") = "grid")
      .def("__repr__", [](const GridSpec& g) {
        return "GridSpec(origin=[" + std::to_string(g.origin.x()) + ", " + std::to_string(g.origin.y()) +
               ", " + std::to_string(g.origin.z()) + "], cell=" + std::to_string(g.cell) + ", shape=(" +
               std::to_string(g.shape[0]) + ", " + std::to_string(g.shape[1]) + ", " +
               std::to_string(g.shape[2]) + "))";
      });
  copyable<GridSpec>(grid);  // a result holds its grid as a read-only view; copy.copy() gives a GridSpec

  m.def(
      "sample_configurations",
      [](const Robot& r, const pyb::object& locked_joint, double locked_angle, std::int64_t N,
         std::uint64_t seed, std::uint64_t first) {
        require(N >= 0, "N: must be >= 0");
        require(std::isfinite(locked_angle), "locked_angle: must be finite (rad)");
        const JointMask mask = parse_locked(r, locked_joint, "locked_joint");
        std::vector<double> lq(r.n(), locked_angle);
        DArray Q = new_array({N, r.n()});
        {
          pyb::gil_scoped_release nogil;
          sample_configurations(r, mask, lq.data(), seed, first, N, Q.mutable_data());
        }
        return Q;
      },
      pyb::arg("robot"), pyb::arg("locked_joint"), pyb::arg("locked_angle"), pyb::arg("N"),
      pyb::arg("seed") = 0, pyb::arg("first") = 0,
      "N Monte Carlo configurations (N, n): joints uniform in their limits, the locked joint at "
      "locked_angle (rad). Sample k depends only on (seed, first + k).");
}
