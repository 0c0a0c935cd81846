// IKPI (SPEC §6) and the DWWIKP map builder.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "freeswing/dwwikp/dwwikp.hpp"
#include "bindings.hpp"
#include "py_collision_world.hpp"
#include "freeswing/core/caps.hpp"

namespace freeswing::py {
JointMask parse_locked(const Robot& r, const pyb::handle& obj, const std::string& arg);
}

using namespace freeswing;
using namespace freeswing::py;

namespace {

KappaScale parse_scale(const std::string& s) {
  if (s == "log") return KappaScale::Log;
  if (s == "linear") return KappaScale::Linear;
  throw InputError("kappa_scale: expected 'log' or 'linear', got '" + s + "'");
}

const char* scale_name(KappaScale k) { return k == KappaScale::Log ? "log" : "linear"; }

IndexRange parse_range(const pyb::dict& d, const char* key) {
  const std::string arg = std::string("ranges['") + key + "']";
  if (!d.contains(key)) throw InputError(arg + ": missing (need manipulability, condition_number, min_singular_value)");
  auto v = pyb::cast<std::vector<double>>(d[key]);
  require(v.size() == 2, arg + ": expected [lo, hi]");
  return {v[0], v[1]};
}

IkpiNormalization parse_norm(const pyb::dict& d, const std::string& scale) {
  IkpiNormalization n;
  for (auto item : d) {
    const auto k = pyb::cast<std::string>(item.first);
    require(k == "manipulability" || k == "condition_number" || k == "min_singular_value" ||
                k == "kappa_scale",
            "ranges: unknown key '" + k + "'");
  }
  n.manipulability = parse_range(d, "manipulability");
  n.condition_number = parse_range(d, "condition_number");
  n.min_singular_value = parse_range(d, "min_singular_value");
  n.kappa_scale = parse_scale(scale);
  n.validate();
  return n;
}

pyb::dict norm_dict(const IkpiNormalization& n) {
  pyb::dict d;
  d["manipulability"] = std::vector<double>{n.manipulability.lo, n.manipulability.hi};
  d["condition_number"] = std::vector<double>{n.condition_number.lo, n.condition_number.hi};
  d["min_singular_value"] = std::vector<double>{n.min_singular_value.lo, n.min_singular_value.hi};
  d["kappa_scale"] = scale_name(n.kappa_scale);
  return d;
}

}  // namespace

void bind_dwwikp(pybind11::module_& m) {
  m.def(
      "ikpi_ranges",
      [](const pyb::object& w, const pyb::object& kappa, const pyb::object& smin,
         const std::string& kappa_scale) {
        DArray W = as_darray(w, "manipulability"), K = as_darray(kappa, "condition_number"),
               S = as_darray(smin, "min_singular_value");
        require(W.size() == K.size() && W.size() == S.size(), "indices: arrays differ in size");
        IndexRangeAccumulator acc;
        for (pyb::ssize_t i = 0; i < W.size(); ++i) {
          const DegradedIndices d{W.data()[i], K.data()[i], S.data()[i]};
          require(!std::isnan(d.manipulability) && !std::isnan(d.condition_number) &&
                      !std::isnan(d.min_singular_value),
                  "indices: contain NaN");
          acc.add(d);
        }
        return norm_dict(acc.normalization(parse_scale(kappa_scale)));
      },
      pyb::arg("manipulability"), pyb::arg("condition_number"), pyb::arg("min_singular_value"),
      pyb::arg("kappa_scale") = "log",
      "Normalization ranges [min, max] of a sample set's indices (κ: finite values only).");

  m.def(
      "ikpi_from_indices",
      [](const pyb::object& w, const pyb::object& kappa, const pyb::object& smin,
         const pyb::dict& ranges, const std::string& kappa_scale) {
        DArray W = as_darray(w, "manipulability"), K = as_darray(kappa, "condition_number"),
               S = as_darray(smin, "min_singular_value");
        require(W.size() == K.size() && W.size() == S.size(), "indices: arrays differ in size");
        const IkpiNormalization n = parse_norm(ranges, kappa_scale);
        for (pyb::ssize_t i = 0; i < W.size(); ++i)
          require(!std::isnan(W.data()[i]) && !std::isnan(K.data()[i]) && !std::isnan(S.data()[i]),
                  "indices: contain NaN (element " + std::to_string(i) + ")");
        std::vector<pyb::ssize_t> shape(W.shape(), W.shape() + W.ndim());
        DArray u(shape);
        {
          pyb::gil_scoped_release nogil;
          ikpi_batch(W.data(), K.data(), S.data(), W.size(), n, u.mutable_data());
        }
        return u;
      },
      pyb::arg("manipulability"), pyb::arg("condition_number"), pyb::arg("min_singular_value"),
      pyb::arg("ranges"), pyb::arg("kappa_scale") = "log",
      "IKPI u = N(w) + N(s) + 1 − N(κ) ∈ [0, 3] (SPEC §6) of index arrays.");

  m.def(
      "build_dwwikp",
      [](const Robot& r, const pyb::object& failed_joint, double locked_angle,
         const Eigen::Matrix3d& attitude, const std::string& mode, std::int64_t samples,
         std::uint64_t seed, double cell, const pyb::object& box, const pyb::object& ranges,
         const std::string& kappa_scale, double characteristic_length, double memory_cap_mb,
         const pyb::object& progress, const pyb::object& branch_start, double branch_max_step,
         const std::string& branch_solver, const pyb::object& collision, double branch_start_step,
         int ik_multistart_seeds, int ik_sweep_samples) {
        const JointMask mask = parse_locked(r, failed_joint, "failed_joint");
        require(mask && !(mask & (mask - 1)), "failed_joint: exactly one joint");
        MapOptions o;
        o.mode = parse_map_mode(mode);
        o.samples = samples;
        o.seed = seed;
        o.cell = cell;
        o.kappa_scale = parse_scale(kappa_scale);
        o.char_length = characteristic_length;
        require(std::isfinite(memory_cap_mb) && memory_cap_mb > 0, "memory_cap_mb: must be > 0");
        o.memory_cap_bytes = caps::memory_budget(memory_cap_mb * (1 << 20), "memory_cap_mb");
        if (!box.is_none()) {
          auto b = pyb::cast<std::vector<double>>(box);
          require(b.size() == 6, "box: expected [xmin, ymin, zmin, xmax, ymax, zmax] (m)");
          o.has_box = true;
          o.box_lo = {b[0], b[1], b[2]};
          o.box_hi = {b[3], b[4], b[5]};
        }
        if (!ranges.is_none()) {
          o.has_ranges = true;
          o.ranges = parse_norm(pyb::cast<pyb::dict>(ranges), kappa_scale);
        }
        if (!branch_start.is_none()) {
          DArray b = as_darray(branch_start, "branch_start");
          require(b.ndim() == 1, "branch_start: expected a 1-D configuration (rad)");
          o.branch_start = Eigen::Map<const Eigen::VectorXd>(b.data(), b.size());
        }
        o.branch_max_step = branch_max_step;
        o.branch_start_step = branch_start_step;
        if (ik_multistart_seeds > 0) o.ik.multistart_seeds = ik_multistart_seeds;
        if (ik_sweep_samples > 0) o.ik.sweep_samples = ik_sweep_samples;
        require(branch_solver == "continuation" || branch_solver == "per-cell",
                "branch_solver: expected 'continuation' or 'per-cell', got '" + branch_solver + "'");
        o.branch_per_cell = branch_solver == "per-cell";
        if (!collision.is_none()) {
          const PyWorld& w = pyb::cast<const PyWorld&>(collision);
          require(w.robot->n() == r.n() && w.robot->name() == r.name(),
                  "collision: a CollisionWorld of another robot ('" + w.robot->name() + "')");
          o.collision = w.world.get();
        }
        if (!progress.is_none()) {
          o.progress = [progress](const char* stage, double f) {
            pyb::gil_scoped_acquire gil;
            progress(stage, f);
          };
        }
        DwwikpMap map;
        {
          pyb::gil_scoped_release nogil;
          map = build_dwwikp(r, __builtin_ctz(mask), locked_angle, attitude, o);
        }
        pyb::dict d;
        d["origin"] = map.grid.origin;
        d["cell"] = map.grid.cell;
        d["shape"] = map.grid.shape;
        d["ikpi"] = grid_array(map.ikpi, map.grid);
        pyb::array_t<std::int32_t> cnt({map.grid.shape[0], map.grid.shape[1], map.grid.shape[2]});
        std::copy(map.count.begin(), map.count.end(), cnt.mutable_data());
        d["count"] = cnt;
        d["manipulability"] = grid_array(map.manipulability, map.grid);
        d["condition_number"] = grid_array(map.condition_number, map.grid);
        d["min_singular_value"] = grid_array(map.min_singular_value, map.grid);
        d["ranges"] = norm_dict(map.normalization);
        d["samples"] = map.samples;
        d["sample_lo"] = map.sample_lo;
        d["sample_hi"] = map.sample_hi;
        d["coverage_ratio"] = map.coverage_ratio();
        d["reachable_cells"] = map.reachable_cells();
        if (!map.collision.empty()) d["collision"] = grid_array(map.collision, map.grid);
        if (map.mode == MapMode::FixedAttitudeBranch) {
          pyb::array_t<float> bq({map.grid.shape[0], map.grid.shape[1], map.grid.shape[2],
                                  static_cast<pyb::ssize_t>(map.joints)});
          std::copy(map.branch_q.begin(), map.branch_q.end(), bq.mutable_data());
          d["branch_q"] = bq;
          pyb::dict b;
          b["start_cell"] = map.grid.unflat(map.branch.start_cell);
          b["start_distance_deg"] = map.branch.start_distance * 180 / M_PI;
          b["start_continued"] = map.branch.start_continued;
          b["max_step_deg"] = map.branch.max_step * 180 / M_PI;
          b["rejected_steps"] = map.branch.rejected_steps;
          b["rejected_seams"] = map.branch.rejected_seams;
          b["solver"] = map.branch.per_cell ? "per-cell" : "continuation";
          d["branch"] = b;
        }
        return d;
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("locked_angle"), pyb::arg("attitude"),
      pyb::arg("mode") = "fixed-attitude", pyb::arg("samples") = 200000, pyb::arg("seed") = 0,
      pyb::arg("cell") = 0.0, pyb::arg("box") = pyb::none(), pyb::arg("ranges") = pyb::none(),
      pyb::arg("kappa_scale") = "log", pyb::arg("characteristic_length") = 0.0,
      pyb::arg("memory_cap_mb") = 2048.0, pyb::arg("progress") = pyb::none(),
      pyb::arg("branch_start") = pyb::none(), pyb::arg("branch_max_step") = 0.0,
      pyb::arg("branch_solver") = "continuation", pyb::arg("collision") = pyb::none(),
      pyb::arg("branch_start_step") = 0.0, pyb::arg("ik_multistart_seeds") = 0,
      pyb::arg("ik_sweep_samples") = 0,
      "The DWWIKP grid (SPEC §6) as a dict of layers and metadata; see freeswing.build_map.");
}
