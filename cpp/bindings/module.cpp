#include "bindings.hpp"
#include "typed.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "freeswing C++ core";
  // Explicit order: each part may use the types bound by the parts before it.
  freeswing::py::bind_read_only_view(m);  // results hold their options through it
  bind_robot(m);
  bind_output(m);
  bind_collision(m);
  bind_grid(m);
  bind_workspace(m);
  bind_trajectory(m);
  bind_scenario(m);
  bind_lock_angle(m);
  bind_dwwikp(m);
  bind_dynamics(m);
  bind_planning(m);
  bind_ik(m);
  bind_treatment(m);  // its results hold every stage's result types
}
