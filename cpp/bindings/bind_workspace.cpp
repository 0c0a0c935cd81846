// Monte Carlo degraded workspace occupancy on a common grid.
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "freeswing/lock_angle/workspace_occupancy.hpp"
#include "bindings.hpp"

using namespace freeswing;
using namespace freeswing::py;

void bind_workspace(pybind11::module_& m) {
  pyb::class_<WorkspaceOccupancy>(m, "WorkspaceOccupancy",
                                  "Monte Carlo degraded workspaces of candidate locked angles on one common grid.")
      .def(pyb::init([](const Robot& r, const pyb::object& failed_joint, std::vector<double> angles,
                        const GridSpec& grid, std::uint64_t seed, double memory_cap_bytes) {
             return new WorkspaceOccupancy(r, one_joint(r, failed_joint), std::move(angles), grid,
                                           seed, memory_cap_bytes);
           }),
           pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("angles"), pyb::arg("grid"),
           pyb::arg("seed") = 0, pyb::arg("memory_cap_bytes") = 2e9, pyb::keep_alive<1, 2>())
      .def_static(
          "common_grid",
          [](const Robot& r, const pyb::object& failed_joint, const std::vector<double>& angles,
             double cell, std::uint64_t seed, std::int64_t pilot) {
            const int k = one_joint(r, failed_joint);  // needs the GIL
            pyb::gil_scoped_release nogil;
            return WorkspaceOccupancy::common_grid(r, k, angles, cell, seed, pilot);
          },
          pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("angles"), pyb::arg("cell") = 0.5,
          pyb::arg("seed") = 0, pyb::arg("pilot") = 20000)
      .def("add_samples",
           [](WorkspaceOccupancy& w, std::int64_t N) {
             pyb::gil_scoped_release nogil;
             w.add_samples(N);
           },
           pyb::arg("N"), "Continue every candidate's sample stream by N samples.")
      .def_property_readonly("samples", &WorkspaceOccupancy::samples)
      .def_property_readonly("grid", &WorkspaceOccupancy::grid)
      .def_property_readonly("angles", &WorkspaceOccupancy::angles)
      .def("occupied", &WorkspaceOccupancy::occupied, "Occupied cells per candidate.")
      .def("outside", &WorkspaceOccupancy::outside, "Samples that fell outside the grid, per candidate.")
      .def(
          "cells",
          [](const WorkspaceOccupancy& w, int c) {
            require(c >= 0 && c < static_cast<int>(w.angles().size()), "candidate: out of range");
            const auto& g = w.grid();
            pyb::array_t<bool> out({g.shape[0], g.shape[1], g.shape[2]});
            const auto& mk = w.cells(c);
            std::copy(mk.begin(), mk.end(), out.mutable_data());
            return out;
          },
          pyb::arg("candidate"), "Occupancy (nx, ny, nz) bool array of one candidate.");
}
