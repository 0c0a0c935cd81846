#pragma once
// The parts of the freeswing._core module, one file each (bind_<part>.cpp). module.cpp binds
// them in the order listed there: types before the functions that use them.
#include <pybind11/pybind11.h>

void bind_robot(pybind11::module_& m);
void bind_output(pybind11::module_& m);
void bind_collision(pybind11::module_& m);
void bind_grid(pybind11::module_& m);
void bind_workspace(pybind11::module_& m);
void bind_trajectory(pybind11::module_& m);
void bind_scenario(pybind11::module_& m);
void bind_lock_angle(pybind11::module_& m);
void bind_treatment(pybind11::module_& m);
void bind_dwwikp(pybind11::module_& m);
void bind_dynamics(pybind11::module_& m);
void bind_planning(pybind11::module_& m);
void bind_ik(pybind11::module_& m);
