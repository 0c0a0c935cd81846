#pragma once
// Each binding file registers itself with FREESWING_BINDING(name, order) { … } — adding a
// module part is one new file. Parts are bound in ascending `order` (types before users).
#include <pybind11/pybind11.h>

#include <functional>
#include <string>

namespace freeswing::py {

using BindFn = void (*)(pybind11::module_&);

struct Registration {
  Registration(int order, const char* name, BindFn fn);
};

void bind_all(pybind11::module_& m);

}  // namespace freeswing::py

#define FREESWING_BINDING(name, order)                                                  \
  static void freeswing_bind_##name(pybind11::module_& m);                              \
  static ::freeswing::py::Registration freeswing_reg_##name(order, #name,               \
                                                            &freeswing_bind_##name);    \
  static void freeswing_bind_##name(pybind11::module_& m)
