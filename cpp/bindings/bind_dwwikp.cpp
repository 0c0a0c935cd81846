// The IKPI (docs/method.md §6, paper Eqs. 24-26) and the DWWIKP map builder: options, the
// normalization and the map as typed classes.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/dwwikp/dwwikp.hpp"
#include "freeswing/dwwikp/map_json.hpp"
#include "typed.hpp"
#include "freeswing/core/caps.hpp"
#include "py_collision_world.hpp"

using namespace freeswing;
using namespace freeswing::py;

namespace {

// A normalization given as an IkpiNormalization or as its dict form (map metadata, JSON):
// {"manipulability": [lo, hi], "condition_number": [lo, hi], "min_singular_value": [lo, hi],
//  "kappa_scale": "log"}; kappa_scale (if given) overrides the dict's.
IkpiNormalization as_normalization(const pyb::handle& obj, const std::string& kappa_scale) {
  IkpiNormalization n;
  if (pyb::isinstance<IkpiNormalization>(obj)) {
    n = obj.cast<IkpiNormalization>();
  } else {
    require(pyb::isinstance<pyb::dict>(obj), "ranges: expected an IkpiNormalization or a dict of [lo, hi]");
    const auto d = pyb::reinterpret_borrow<pyb::dict>(obj);
    for (auto item : d) {
      const auto k = pyb::cast<std::string>(item.first);
      require(k == "manipulability" || k == "condition_number" || k == "min_singular_value" || k == "kappa_scale",
              "ranges: unknown key '" + k + "'");
    }
    auto range = [&](const char* key) {
      const std::string arg = std::string("ranges['") + key + "']";
      require(d.contains(key), arg + ": missing (need manipulability, condition_number, min_singular_value)");
      auto v = pyb::cast<std::vector<double>>(d[key]);
      require(v.size() == 2, arg + ": expected [lo, hi]");
      return IndexRange{v[0], v[1]};
    };
    n.manipulability = range("manipulability");
    n.condition_number = range("condition_number");
    n.min_singular_value = range("min_singular_value");
    if (d.contains("kappa_scale")) n.kappa_scale = parse_kappa_scale(pyb::cast<std::string>(d["kappa_scale"]));
  }
  if (!kappa_scale.empty()) n.kappa_scale = parse_kappa_scale(kappa_scale);
  n.validate();
  return n;
}

struct IndexArrays {
  DArray w, k, s;
};
IndexArrays index_arrays(const pyb::object& w, const pyb::object& kappa, const pyb::object& smin) {
  IndexArrays a{as_darray(w, "manipulability"), as_darray(kappa, "condition_number"),
                as_darray(smin, "min_singular_value")};
  require(a.w.size() == a.k.size() && a.w.size() == a.s.size(), "indices: arrays differ in size");
  for (pyb::ssize_t i = 0; i < a.w.size(); ++i)
    require(!std::isnan(a.w.data()[i]) && !std::isnan(a.k.data()[i]) && !std::isnan(a.s.data()[i]),
            "indices: contain NaN (element " + std::to_string(i) + ")");
  return a;
}

template <class T>
pyb::array_t<T> layer(const std::vector<T>& v, const GridSpec& g) {
  return grid_array(v, g);
}

}  // namespace

void bind_dwwikp(pybind11::module_& m) {
  auto range = pyb::class_<IndexRange>(m, "IndexRange", "A normalization range [lo, hi].")
      .def(pyb::init([](double lo, double hi) { return IndexRange{lo, hi}; }), pyb::arg("lo"), pyb::arg("hi"))
      .def_readwrite("lo", &IndexRange::lo)
      .def_readwrite("hi", &IndexRange::hi);
  typed(copyable<IndexRange>(range));

  auto norm = pyb::class_<IkpiNormalization>(m, "IkpiNormalization",
                                             "The IKPI normalization: a range per index and the scale of kappa.")
      .def(pyb::init<>())
      .def_readwrite("manipulability", &IkpiNormalization::manipulability)
      .def_readwrite("condition_number", &IkpiNormalization::condition_number, "in kappa units, on either scale")
      .def_readwrite("min_singular_value", &IkpiNormalization::min_singular_value)
      .def_property("kappa_scale", [](const IkpiNormalization& n) { return std::string(kappa_scale_name(n.kappa_scale)); },
                    [](IkpiNormalization& n, const std::string& s) { n.kappa_scale = parse_kappa_scale(s); },
                    "'log' (default) or 'linear'")
      .def_static("from_dict", [](const pyb::dict& d) { return as_normalization(d, ""); }, pyb::arg("d"),
                  "From the dict form of map metadata ({'manipulability': [lo, hi], ...}).");
  typed(copyable<IkpiNormalization>(norm));
  with_json<IkpiNormalization>(norm);

  auto bi = pyb::class_<BranchInfo>(m, "BranchInfo", "What the fixed-attitude-branch continuation did.");
  readonly(bi, FS_FIELD(BranchInfo, start_cell, "flat index of the start's cell"),
               FS_FIELD(BranchInfo, start_distance, "rad"),
               FS_FIELD(BranchInfo, start_continued),
               FS_FIELD(BranchInfo, max_step, "rad, the neighbour threshold used"),
               FS_FIELD(BranchInfo, rejected_steps),
               FS_FIELD(BranchInfo, rejected_seams));
  bi.def_property_readonly("solver", [](const BranchInfo& b) { return std::string(b.per_cell ? "per-cell" : "continuation"); });
  typed(bi);

  auto opt = pyb::class_<MapOptions>(m, "MapOptions", "Options of the DWWIKP map builder (metres, radians).")
      .def_property("mode", [](const MapOptions& o) { return std::string(map_mode_name(o.mode)); },
                    [](MapOptions& o, const std::string& s) { o.mode = parse_map_mode(s); },
                    "'fixed-attitude' (default), 'fixed-attitude-branch' or 'monte-carlo'")
      .def_readwrite("samples", &MapOptions::samples, "Monte Carlo samples (the map itself in monte-carlo mode)")
      .def_readwrite("seed", &MapOptions::seed)
      .def_readwrite("cell", &MapOptions::cell, "m (0 = the arm's reach / 25)")
      .def_property("box",
                    [](const MapOptions& o) -> pyb::object {
                      if (!o.has_box) return pyb::none();
                      return pyb::cast(std::vector<double>{o.box_lo.x(), o.box_lo.y(), o.box_lo.z(), o.box_hi.x(),
                                                           o.box_hi.y(), o.box_hi.z()});
                    },
                    [](MapOptions& o, const pyb::object& v) {
                      o.has_box = !v.is_none();
                      if (!o.has_box) return;
                      const auto b = pyb::cast<std::vector<double>>(v);
                      require(b.size() == 6, "box: expected [xmin, ymin, zmin, xmax, ymax, zmax] (m)");
                      o.box_lo = {b[0], b[1], b[2]};
                      o.box_hi = {b[3], b[4], b[5]};
                    },
                    "[xmin, ymin, zmin, xmax, ymax, zmax] m; None = the samples' bounding box, snapped")
      .def_property("ranges", [](const MapOptions& o) -> pyb::object { return o.has_ranges ? pyb::cast(o.ranges) : pyb::none(); },
                    [](MapOptions& o, const pyb::object& v) {
                      o.has_ranges = !v.is_none();
                      if (o.has_ranges) o.ranges = as_normalization(v, "");
                    },
                    "fixed normalization (an IkpiNormalization or its dict); None = min/max of the samples")
      .def_property("kappa_scale", [](const MapOptions& o) { return std::string(kappa_scale_name(o.kappa_scale)); },
                    [](MapOptions& o, const std::string& s) { o.kappa_scale = parse_kappa_scale(s); },
                    "scale of kappa when the ranges come from the samples")
      .def_readwrite("characteristic_length", &MapOptions::char_length, "m, the indices' length scale (0 = none)")
      .def_readwrite("memory_cap_bytes", &MapOptions::memory_cap_bytes)
      .def_readwrite("chunk", &MapOptions::chunk, "samples or cells per progress step")
      .def_property("branch_start",
                    [](const MapOptions& o) -> pyb::object { return o.branch_start.size() ? pyb::cast(o.branch_start) : pyb::none(); },
                    [](MapOptions& o, const pyb::object& v) {
                      if (v.is_none()) { o.branch_start.resize(0); return; }
                      DArray b = as_darray(v, "branch_start");
                      require(b.ndim() == 1, "branch_start: expected a 1-D configuration (rad)");
                      o.branch_start = Eigen::Map<const Eigen::VectorXd>(b.data(), b.size());
                    },
                    "fixed-attitude-branch: the configuration (rad) where the branch starts")
      .def_readwrite("branch_max_step", &MapOptions::branch_max_step,
                     "rad, largest joint difference between neighbouring cells' solutions (0 = default)")
      .def_property("branch_solver", [](const MapOptions& o) { return std::string(o.branch_per_cell ? "per-cell" : "continuation"); },
                    [](MapOptions& o, const std::string& s) {
                      require(s == "continuation" || s == "per-cell",
                              "branch_solver: expected 'continuation' or 'per-cell', got '" + s + "'");
                      o.branch_per_cell = s == "per-cell";
                    }, "fixed-attitude-branch: 'continuation' (default) or 'per-cell'")
      .def_readwrite("branch_start_step", &MapOptions::branch_start_step,
                     "fixed-attitude-branch: m per continuation step from the start to its cell centre "
                     "(0 = the arm's default)")
      .def_readwrite("branch_start_attitude_step", &MapOptions::branch_start_attitude_step, "rad, likewise of attitude")
      .def_readwrite("branch_start_joint_step", &MapOptions::branch_start_joint_step, "rad, the largest joint step there")
      .def_property("ik_multistart_seeds", [](const MapOptions& o) { return o.ik.multistart_seeds; },
                    [](MapOptions& o, int v) { o.ik.multistart_seeds = v > 0 ? v : IkOptions{}.multistart_seeds; },
                    "locked IK at the cell centres: multi-start seeds (0 = the solver's default)")
      .def_property("ik_sweep_samples", [](const MapOptions& o) { return o.ik.sweep_samples; },
                    [](MapOptions& o, int v) { o.ik.sweep_samples = v > 0 ? v : IkOptions{}.sweep_samples; },
                    "locked IK at the cell centres: sweep samples (0 = the solver's default)")
      .def_readwrite("sample_buffer_cap_bytes", &MapOptions::sample_buffer_cap_bytes, "tests only");
  typed_options<MapOptions>(opt, {"mode", "samples", "seed", "cell", "box"});
  with_json<MapOptions>(opt);

  auto map = pyb::class_<DwwikpMap>(m, "DwwikpMap", "A DWWIKP map: the grid, its layers (C order) and metadata.");
  readonly(map, FS_FIELD(DwwikpMap, infeasible, "why the map cannot be built for this arm (the branch start); empty when it was"));
  map.def_property_readonly("mode", [](const DwwikpMap& d) { return std::string(map_mode_name(d.mode)); })
      .def_property_readonly("ikpi", [](const DwwikpMap& d) { return layer(d.ikpi, d.grid); },
                             "U_e per cell (float32, NaN = unreachable), a copy")
      .def_property_readonly("count", [](const DwwikpMap& d) { return layer(d.count, d.grid); },
                             "int32: samples in the cell, or IK solutions at its centre")
      .def_property_readonly("manipulability", [](const DwwikpMap& d) { return layer(d.manipulability, d.grid); })
      .def_property_readonly("condition_number", [](const DwwikpMap& d) { return layer(d.condition_number, d.grid); })
      .def_property_readonly("min_singular_value", [](const DwwikpMap& d) { return layer(d.min_singular_value, d.grid); });
  readonly(map, FS_FIELD(DwwikpMap, samples),
                FS_FIELD(DwwikpMap, sample_lo, "m, the samples' bounding box"),
                FS_FIELD(DwwikpMap, sample_hi),
                FS_FIELD(DwwikpMap, joints, "branch mode: joints per branch configuration (else 0)"));
  map.def_property_readonly("branch_q", [](const DwwikpMap& d) -> pyb::object {
            if (d.branch_q.empty()) return pyb::none();
            pyb::array_t<float> bq({d.grid.shape[0], d.grid.shape[1], d.grid.shape[2], static_cast<pyb::ssize_t>(d.joints)});
            std::copy(d.branch_q.begin(), d.branch_q.end(), bq.mutable_data());
            return std::move(bq); }, "fixed-attitude-branch: (nx, ny, nz, n) float32 rad (NaN off the branch); else None")
      .def_readonly("branch", &DwwikpMap::branch)
      .def_property_readonly("collision", [](const DwwikpMap& d) -> pyb::object {
            if (d.collision.empty()) return pyb::none();
            return layer(d.collision, d.grid); },
            "int32 per cell: colliding configurations dropped (branch mode: 1 where the branch's solution "
            "collides); None when no collision world was given")
      .def_property_readonly("reachable_cells", &DwwikpMap::reachable_cells)
      .def_readonly("continuum_cells", &DwwikpMap::continuum_cells,
                    "fixed-attitude: cells whose centre is a self-motion continuum (one family in count)")
      .def_property_readonly("coverage_ratio", &DwwikpMap::coverage_ratio, "samples per cell of the box");
  readonly_view(map, "grid", &DwwikpMap::grid, "the map's grid (read-only)");
  readonly_view(map, "normalization", &DwwikpMap::normalization, "the IKPI's index ranges (read-only)");
  typed(map, {"mode", "grid", "reachable_cells", "samples"});
  with_json<DwwikpMap>(map);

  m.def(
      "ikpi_ranges",
      [](const pyb::object& w, const pyb::object& kappa, const pyb::object& smin, const std::string& kappa_scale) {
        const IndexArrays a = index_arrays(w, kappa, smin);
        IndexRangeAccumulator acc;
        for (pyb::ssize_t i = 0; i < a.w.size(); ++i) acc.add({a.w.data()[i], a.k.data()[i], a.s.data()[i]});
        return acc.normalization(parse_kappa_scale(kappa_scale));
      },
      pyb::arg("manipulability"), pyb::arg("condition_number"), pyb::arg("min_singular_value"),
      pyb::arg("kappa_scale") = "log",
      "The normalization [min, max] of a sample set's indices (kappa: finite values only).");

  m.def(
      "ikpi_from_indices",
      [](const pyb::object& w, const pyb::object& kappa, const pyb::object& smin, const pyb::object& ranges,
         const std::string& kappa_scale) {
        const IndexArrays a = index_arrays(w, kappa, smin);
        const IkpiNormalization n = as_normalization(ranges, kappa_scale);
        std::vector<pyb::ssize_t> shape(a.w.shape(), a.w.shape() + a.w.ndim());
        DArray u(shape);
        {
          pyb::gil_scoped_release nogil;
          ikpi_batch(a.w.data(), a.k.data(), a.s.data(), a.w.size(), n, u.mutable_data());
        }
        return u;
      },
      pyb::arg("manipulability"), pyb::arg("condition_number"), pyb::arg("min_singular_value"),
      pyb::arg("ranges"), pyb::arg("kappa_scale") = "",
      "IKPI u = N(w) + N(s) + 1 - N(kappa) in [0, 3] of index arrays. ranges: an IkpiNormalization or "
      "its dict; kappa_scale: '' = the ranges' own.");

  m.def(
      "build_dwwikp",
      [](const Robot& r, const pyb::object& failed_joint, double locked_angle, const Eigen::Matrix3d& attitude,
         const pyb::object& options, const pyb::object& progress, const pyb::object& collision, const pyb::kwargs& kw) {
        const int k = one_joint(r, failed_joint);
        MapOptions o = options_from<MapOptions>(options, kw, "build_dwwikp");
        require(std::isfinite(o.memory_cap_bytes) && o.memory_cap_bytes > 0, "memory_cap_bytes: must be > 0");
        o.memory_cap_bytes = caps::memory_budget(o.memory_cap_bytes, "memory_cap_bytes");
        o.collision = world_arg(collision, r);  // an argument, not an option: the world must outlive the call
        o.progress = progress_arg(progress);
        pyb::gil_scoped_release nogil;
        return build_dwwikp(r, k, locked_angle, attitude, o);
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("locked_angle"), pyb::arg("attitude"),
      pyb::arg("options") = pyb::none(), pyb::arg("progress") = pyb::none(), pyb::arg("collision") = pyb::none(),
      "The DWWIKP grid. options: a MapOptions; keywords override its fields; collision: a "
      "CollisionWorld of the robot (a colliding configuration counts for no cell). Returns a DwwikpMap; "
      "see freeswing.build_map for the VoxelMap form.");
}
