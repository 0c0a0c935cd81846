// The lock-angle study (SPEC §3).
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>

#include "arrays.hpp"
#include "freeswing/lock_angle/lock_angle_study.hpp"
#include "py_collision_world.hpp"
#include "bindings.hpp"

using namespace freeswing;
using namespace freeswing::py;

namespace {

pyb::dict indices_dict(const DegradedIndices& d) {
  pyb::dict o;
  o["manipulability"] = d.manipulability;
  o["condition_number"] = d.condition_number;
  o["min_singular_value"] = d.min_singular_value;
  return o;
}

}  // namespace

namespace freeswing::py {

pyb::dict lock_result_dict(const Robot& r, const LockAngleResult& R, int seeds) {
  pyb::dict d;
  d["ok"] = R.ok;
  d["message"] = R.message;
  d["failed_joint"] = r.joints()[R.locked].name;
  d["angles"] = R.angles;
  const int n = r.n();
  Eigen::MatrixXd A(R.set_a.size(), n);
  Eigen::VectorXi ai(R.set_a.size());
  Eigen::VectorXd w(R.set_a.size()), k(R.set_a.size()), s(R.set_a.size()), u(R.set_a.size()), mo(R.set_a.size());
  Eigen::Matrix<bool, Eigen::Dynamic, 1> inb(R.set_a.size()), col(R.set_a.size());
  for (size_t i = 0; i < R.set_a.size(); ++i) {
    A.row(i) = R.set_a[i].q.transpose();
    ai(i) = R.set_a[i].angle_index;
    w(i) = R.set_a[i].indices.manipulability;
    k(i) = R.set_a[i].indices.condition_number;
    s(i) = R.set_a[i].indices.min_singular_value;
    inb(i) = R.set_a[i].in_b;
    col(i) = R.set_a[i].collides;
    u(i) = R.set_a[i].ikpi;
    mo(i) = R.set_a[i].motion;
  }
  pyb::dict sa;
  sa["q"] = A;
  sa["angle_index"] = ai;
  sa["manipulability"] = w;
  sa["condition_number"] = k;
  sa["min_singular_value"] = s;
  sa["in_b"] = inb;
  sa["collides"] = col;
  sa["ikpi"] = u;        // NaN except for the B members of tied angles
  sa["motion"] = mo;     // rad, likewise
  d["set_a"] = sa;
  d["set_a_colliding"] = R.set_a_colliding;
  d["set_b_colliding"] = R.set_b_colliding;
  d["set_a_count"] = R.set_a_count;
  d["set_b_count"] = R.set_b_count;
  d["set_c_count"] = R.set_c_count;
  pyb::dict th;
  th["rule"] = R.threshold_rule == ThresholdRule::Absolute ? "absolute" : "top_fraction";
  th["manipulability"] = R.w_min;
  th["condition_number"] = R.kappa_max;
  th["min_singular_value"] = R.s_min;
  d["thresholds"] = th;
  pyb::list cands;
  for (const auto& c : R.candidates) {
    pyb::dict cd;
    cd["angle"] = c.angle;
    cd["volume_m3"] = c.volume;
    cd["volume_std_m3"] = c.volume_std;
    cd["volumes_m3"] = c.volumes;
    cd["configurations"] = c.configurations;
    cd["tied"] = c.tied;
    cd["best_ikpi"] = c.best_ikpi;
    cands.append(cd);
  }
  d["candidates"] = cands;
  pyb::dict g;
  g["origin"] = R.grid.origin;
  g["cell"] = R.grid.cell;
  g["shape"] = R.grid.shape;
  d["grid"] = g;
  d["samples"] = R.samples;
  d["seeds"] = seeds;
  d["best"] = R.best;
  d["best_angle"] = R.best_angle;
  d["best_configuration"] = R.best_q;
  d["choose"] = to_string(R.rule);
  d["best_configuration_index"] = R.best_configuration;
  d["other_rule_configuration_index"] = R.other_rule_configuration;
  d["motion_from"] = R.motion_from;
  if (R.ok) d["best_indices"] = indices_dict(R.set_a[R.best_configuration].indices);
  d["best_by_index"] = pyb::dict();
  if (R.best_by_w >= 0) {
    pyb::dict bb;
    auto one = [&](int i) {
      pyb::dict e = indices_dict(R.set_a[i].indices);
      e["angle"] = R.angles[R.set_a[i].angle_index];
      return e;
    };
    bb["manipulability"] = one(R.best_by_w);
    bb["condition_number"] = one(R.best_by_kappa);
    bb["min_singular_value"] = one(R.best_by_s);
    d["best_by_index"] = bb;
  }
  pyb::list conv;
  for (const auto& c : R.convergence) conv.append(pyb::make_tuple(c.samples, c.best_volume, c.best_angle));
  d["convergence"] = conv;
  pyb::dict t;
  t["ik_s"] = R.time_ik;
  t["volume_s"] = R.time_volume;
  t["total_s"] = R.time_total;
  d["timings"] = t;
  return d;
}

}  // namespace freeswing::py

void bind_lock_angle(pybind11::module_& m) {
  m.def(
      "lock_angle_study",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& pose_obj,
         const Eigen::VectorXd& q_failure, double step, const pyb::object& range,
         const std::optional<std::tuple<double, double, double>>& thresholds, double top_fraction,
         std::int64_t samples, int seeds, std::uint64_t seed, double cell, double tie_sigma,
         double characteristic_length, bool converge, double converge_tol, std::int64_t max_samples,
         const pyb::object& progress, int ik_multistart_seeds, int ik_sweep_samples,
         const std::string& choose, const PyWorld* collision) {
        const int joint = one_joint(r, failed_joint);
        const Frame pose = pose_arg(pose_obj);
        LockAngleOptions o;
        o.step = step;
        if (!range.is_none()) {
          auto rg = range.cast<std::pair<double, double>>();
          o.has_range = true, o.range_lo = rg.first, o.range_hi = rg.second;
        }
        if (thresholds) {
          o.threshold_rule = ThresholdRule::Absolute;
          std::tie(o.w_min, o.kappa_max, o.s_min) = *thresholds;
        } else {
          o.top_fraction = top_fraction;
        }
        if (ik_multistart_seeds > 0) o.ik.multistart_seeds = ik_multistart_seeds;
        if (ik_sweep_samples > 0) o.ik.sweep_samples = ik_sweep_samples;
        o.samples = samples, o.seeds = seeds, o.seed = seed, o.cell = cell, o.tie_sigma = tie_sigma;
        o.char_length = characteristic_length;
        o.converge = converge, o.converge_tol = converge_tol, o.max_samples = max_samples;
        o.choose = parse_choose_rule(choose);
        if (collision) {
          require(collision->robot->n() == r.n() && collision->robot->name() == r.name(),
                  "collision: the world of another robot (" + collision->robot->name() + ")");
          o.collision = collision->world.get();
        }
        std::function<void(const char*, double)> cb;
        if (!progress.is_none()) {
          cb = [progress](const char* s, double f) {
            pyb::gil_scoped_acquire gil;
            progress(s, f);
          };
          o.progress = cb;
        }
        LockAngleResult R;
        {
          pyb::gil_scoped_release nogil;
          R = lock_angle_study(r, joint, pose, q_failure, o);
        }
        return lock_result_dict(r, R, seeds);
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("pose"), pyb::arg("q_failure"),
      pyb::arg("step") = M_PI / 180.0, pyb::arg("range") = pyb::none(),
      pyb::arg("thresholds") = pyb::none(), pyb::arg("top_fraction") = 0.1, pyb::arg("samples") = 0,
      pyb::arg("seeds") = 3, pyb::arg("seed") = 1, pyb::arg("cell") = 0.0, pyb::arg("tie_sigma") = 2.0,
      pyb::arg("characteristic_length") = 0.0, pyb::arg("converge") = false,
      pyb::arg("converge_tol") = 0.01, pyb::arg("max_samples") = 3200000,
      pyb::arg("progress") = pyb::none(), pyb::arg("ik_multistart_seeds") = 0,
      pyb::arg("ik_sweep_samples") = 0, pyb::arg("choose") = "nearest", pyb::arg("collision") = nullptr,
      "The lock-angle study of SPEC §3 (radians). thresholds (w_min, kappa_max, s_min): the "
      "absolute filter; None: the best top_fraction of set A on all three indices. samples / cell "
      "0: the arm's defaults (docs/defaults.md). choose: 'nearest' (least joint motion from q_failure "
      "with the failed joint at each candidate angle, then IKPI) or 'ikpi' (IKPI first). collision: "
      "a CollisionWorld (its colliding members of set A leave set B). Returns a dict; ok=False with a message when no "
      "angle qualifies.");
}
