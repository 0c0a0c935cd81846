#include <algorithm>
#include <vector>

#include "registry.hpp"

namespace freeswing::py {

namespace {
struct Entry {
  int order;
  std::string name;
  BindFn fn;
};
std::vector<Entry>& entries() {
  static std::vector<Entry> e;
  return e;
}
}  // namespace

Registration::Registration(int order, const char* name, BindFn fn) {
  entries().push_back({order, name, fn});
}

void bind_all(pybind11::module_& m) {
  auto e = entries();
  std::stable_sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) {
    return a.order != b.order ? a.order < b.order : a.name < b.name;
  });
  for (const auto& x : e) x.fn(m);
}

}  // namespace freeswing::py

PYBIND11_MODULE(_core, m) {
  m.doc() = "freeswing C++ core";
  freeswing::py::bind_all(m);
}
