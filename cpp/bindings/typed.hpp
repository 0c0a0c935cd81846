#pragma once
// Typed options and results for Python. Every bound class gets
//   - fields typed in the generated stubs: read-write for options (def_readwrite), read-only for
//     results (def_readonly, `readonly(cls, FS_FIELD(...))`; the options a result holds are
//     ReadOnlyViews, `readonly_view`);
//   - a short __repr__ of a few chosen fields (arrays shown by their shape);
//   - to_dict(): {field: value} in the object's own units (rad, m, s; arrays as numpy, nested
//     results as dicts);
//   - to_json() where the C++ core has a serialiser: the very text the app and the CLI write
//     (units labelled in the keys, `_deg` for degrees).
// Options classes also take their fields as keyword arguments (`PlanRequest(u_min=1.5)`), copy
// with copy.copy, and the functions taking them accept `options=` plus keyword overrides.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <vector>

#include "freeswing/core/error.hpp"

namespace freeswing::py {

namespace pyb = pybind11;

// The public fields of a bound object, in declaration order: the type's properties.
inline std::vector<std::string> field_names(const pyb::handle& self) {
  std::vector<std::string> names;
  const pyb::object property = pyb::module_::import("builtins").attr("property");
  for (auto item : pyb::type::of(self).attr("__dict__").attr("items")()) {
    const auto kv = pyb::reinterpret_borrow<pyb::tuple>(item);
    const std::string k = kv[0].cast<std::string>();
    if (!k.empty() && k[0] != '_' && pyb::isinstance(kv[1], property)) names.push_back(k);
  }
  return names;
}

// A value made plain for to_dict: typed objects → dicts, lists of them → lists of dicts.
inline pyb::object plain(const pyb::handle& v) {
  if (pyb::hasattr(v, "to_dict") && !pyb::isinstance<pyb::type>(v)) return v.attr("to_dict")();
  if (pyb::isinstance<pyb::list>(v) || pyb::isinstance<pyb::tuple>(v)) {
    pyb::list out;
    for (auto x : v) out.append(plain(x));
    return std::move(out);
  }
  return pyb::reinterpret_borrow<pyb::object>(v);
}

inline pyb::dict fields_dict(const pyb::handle& self) {
  pyb::dict d;
  for (const auto& k : field_names(self)) d[pyb::str(k)] = plain(self.attr(k.c_str()));
  return d;
}

// One field for a repr: numbers with 6 significant digits, strings quoted (cut at 40
// characters), arrays and lists by their size, nested objects by their class name.
inline std::string repr_value(const pyb::handle& v);

// Small sequences of scalars are shown whole: (0.5, 1, 2); larger ones by their size.
inline std::string repr_items(const pyb::handle& seq, const char* open, const char* close) {
  if (pyb::len(seq) > 6) return "[" + std::to_string(pyb::len(seq)) + " items]";
  std::string s = open;
  bool first = true;
  for (auto x : seq) {
    if (!(pyb::isinstance<pyb::float_>(x) || pyb::isinstance<pyb::int_>(x) || pyb::isinstance<pyb::str>(x)))
      return "[" + std::to_string(pyb::len(seq)) + " items]";
    s += (first ? "" : ", ") + repr_value(x);
    first = false;
  }
  return s + close;
}

inline std::string repr_value(const pyb::handle& v) {
  if (v.is_none()) return "None";
  if (pyb::isinstance<pyb::bool_>(v)) return v.cast<bool>() ? "True" : "False";
  if (pyb::isinstance<pyb::int_>(v)) return pyb::str(v).cast<std::string>();
  if (pyb::isinstance<pyb::float_>(v)) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v.cast<double>());
    return b;
  }
  if (pyb::isinstance<pyb::str>(v)) {
    std::string s = v.cast<std::string>();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return pyb::repr(pyb::str(s)).cast<std::string>();
  }
  if (pyb::isinstance<pyb::array>(v)) {
    const auto a = pyb::reinterpret_borrow<pyb::array>(v);
    if (a.ndim() == 0) return repr_value(v.attr("item")());
    if (a.ndim() == 1 && a.size() <= 6) return repr_items(v.attr("tolist")(), "[", "]");
    std::string s = "array(";
    for (pyb::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? "×" : "") + std::to_string(a.shape(i));
    return s + ")";
  }
  if (pyb::isinstance<pyb::tuple>(v)) return repr_items(v, "(", ")");
  if (pyb::isinstance<pyb::list>(v)) return repr_items(v, "[", "]");
  if (pyb::isinstance<pyb::dict>(v))
    return pyb::len(v) ? "{" + std::to_string(pyb::len(v)) + " items}" : "{}";
  if (pyb::hasattr(pyb::type::of(v), "viewed_type"))  // a ReadOnlyView: named by what it views
    return "<" + v.attr("viewed_type").attr("__name__").cast<std::string>() + ">";
  return "<" + pyb::type::of(v).attr("__name__").cast<std::string>() + ">";
}

inline std::string short_repr(const pyb::handle& self, const std::vector<std::string>& fields) {
  std::string s = pyb::type::of(self).attr("__name__").cast<std::string>() + "(";
  bool first = true;
  for (const auto& k : fields.empty() ? field_names(self) : fields) {
    s += (first ? "" : ", ") + k + "=" + repr_value(self.attr(k.c_str()));
    first = false;
  }
  return s + ")";
}

// A read-only view of an object a result holds by value that is writable elsewhere (the options
// a stage was run with, its grid): reads go through (nested objects as views too), assignment is
// an AttributeError; copy.copy() gives a writable copy.
struct ReadOnlyView {
  pyb::object target;
};

// What a view views (an argument given as a result's options is taken as those options).
inline pyb::object unwrap_view(const pyb::object& o) {
  return pyb::isinstance<ReadOnlyView>(o) ? o.cast<const ReadOnlyView&>().target : o;
}

// Sets each keyword on obj (a bound options object); unknown names are an InputError naming the
// function and the known fields.
inline void set_fields(pyb::object& obj, const pyb::dict& kw, const std::string& what) {
  if (kw.empty()) return;
  const auto names = field_names(obj);
  for (auto item : kw) {
    const std::string k = item.first.cast<std::string>();
    bool known = false;
    for (const auto& n : names) known = known || n == k;
    if (!known) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw InputError(what + ": unknown option '" + k + "' (known: " + list + ")");
    }
    try {
      obj.attr(k.c_str()) = item.second;
    } catch (pyb::error_already_set& e) {
      if (!e.matches(PyExc_TypeError)) throw;
      throw InputError(what + ": option '" + k + "': expected " +
                       pyb::str(pyb::type::of(obj.attr(k.c_str())).attr("__name__")).cast<std::string>() +
                       ", got " + pyb::repr(item.second).cast<std::string>());
    }
  }
}

// Options T from `options` (None = T's defaults; else a T, copied) and keyword overrides.
template <class T>
T options_from(const pyb::object& options, const pyb::dict& kw, const std::string& what) {
  pyb::object o = options.is_none() ? pyb::cast(T()) : pyb::cast(T(unwrap_view(options).cast<const T&>()));
  set_fields(o, kw, what);
  return o.cast<T>();
}

// __repr__, to_dict, and for options: keyword constructor and copies.
template <class Cls>
Cls& typed(Cls& c, std::vector<std::string> repr_fields = {}) {
  c.def("__repr__", [repr_fields](const pyb::object& self) { return short_repr(self, repr_fields); });
  c.def("to_dict", [](const pyb::object& self) { return fields_dict(self); },
        "The fields as a dict (own units; arrays as numpy, nested results as dicts).");
  return c;
}

// copy.copy / copy.deepcopy: a value of its own (a result's read-only view copies through these).
template <class T, class Cls>
Cls& copyable(Cls& c) {
  c.def("__copy__", [](const T& x) { return T(x); });
  c.def("__deepcopy__", [](const T& x, const pyb::dict&) { return T(x); }, pyb::arg("memo"));
  return c;
}

template <class T, class Cls>
Cls& typed_options(Cls& c, std::vector<std::string> repr_fields = {}) {
  c.def(pyb::init([](const pyb::kwargs& kw) {
          pyb::object o = pyb::cast(T());
          set_fields(o, kw, pyb::type::of(o).attr("__name__").cast<std::string>());
          return o.cast<T>();
        }),
        "Defaults, with any field given as a keyword.");
  copyable<T>(c);
  return typed(c, std::move(repr_fields));
}

// Read-only fields, each named once with its member and doc:
//   readonly(cls, FS_FIELD(T, member, "doc"), FS_FIELD(T, other), ...);
// (def_readonly for each, in order: the same properties as one .def_readonly chain).
template <class T, class D>
struct Field {
  const char* name;
  D T::*member;
  const char* doc;
};
template <class T, class D>
Field<T, D> field(const char* name, D T::*member, const char* doc = "") { return {name, member, doc}; }
// FS_FIELD(T, member) or FS_FIELD(T, member, "doc"): the name is the member's.
#define FS_FIELD(T, ...) FS_FIELD_(T, __VA_ARGS__, "")
#define FS_FIELD_(T, member, doc, ...) ::freeswing::py::field(#member, &T::member, doc)

template <class Cls, class... F>
Cls& readonly(Cls& c, const F&... f) {
  (c.def_readonly(f.name, f.member, f.doc), ...);
  return c;
}

inline pyb::object read_only_view(pyb::object v) {
  const pyb::handle t = pyb::type::of(v);
  const bool bound = pyb::hasattr(t, "__module__") && pyb::str(t.attr("__module__")).cast<std::string>() == "freeswing._core";
  if (!bound || pyb::hasattr(t, "__members__") || pyb::isinstance<ReadOnlyView>(v)) return v;  // enums stay
  return pyb::cast(ReadOnlyView{std::move(v)});
}

// Binds ReadOnlyView once (module.cpp, before the results).
inline void bind_read_only_view(pyb::module_& m) {
  pyb::class_<ReadOnlyView>(m, "ReadOnlyView",
                            "A read-only view of the options (or grid) a result holds: reads go through, assignment "
                            "raises AttributeError; copy.copy() gives a writable copy.")
      .def("__getattr__", [](const ReadOnlyView& v, const std::string& k) {
             return read_only_view(v.target.attr(k.c_str())); })
      .def("__setattr__", [](const ReadOnlyView& v, const std::string& k, const pyb::object&) {
             const std::string cls = pyb::type::of(v.target).attr("__name__").cast<std::string>();
             throw pyb::attribute_error(cls + "." + k + ": read-only (held by a result: what it was run with; "
                                        "copy.copy() gives a writable " + cls + ")"); })
      .def("__dir__", [](const ReadOnlyView& v) { return pyb::module_::import("builtins").attr("dir")(v.target); })
      .def("__repr__", [](const ReadOnlyView& v) { return pyb::repr(v.target); })
      .def("__copy__", [](const ReadOnlyView& v) { return pyb::module_::import("copy").attr("copy")(v.target); })
      .def("__deepcopy__", [](const ReadOnlyView& v, const pyb::dict& memo) {
             return pyb::module_::import("copy").attr("deepcopy")(v.target, memo); }, pyb::arg("memo"))
      .def_property_readonly("viewed_type", [](const ReadOnlyView& v) { return pyb::type::of(v.target); },
                             "the class of the object viewed");
}

// A field of a result holding such an object: a ReadOnlyView of it (kept alive by the result).
template <class Cls, class T, class D>
Cls& readonly_view(Cls& c, const char* name, D T::*member, const char* doc = "") {
  c.def_property_readonly(name, [member](const pyb::object& self) {
    const T& t = self.cast<const T&>();
    return read_only_view(pyb::cast(&(t.*member), pyb::return_value_policy::reference_internal, self));
  }, doc);
  return c;
}

// to_json(): the core's serialiser `std::string to_json(const T&)`.
template <class T, class Cls>
Cls& with_json(Cls& c) {
  c.def("to_json", [](const T& x) { return to_json(x); },
        "The JSON text the app and the CLI write for this object (units in the key names).");
  return c;
}

}  // namespace freeswing::py
