// The lock-angle study (docs/method.md §3, paper §2.2): options and result classes.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>

#include "arrays.hpp"
#include "py_collision_world.hpp"
#include "bindings.hpp"
#include "freeswing/lock_angle/lock_angle_json.hpp"
#include "freeswing/lock_angle/lock_angle_study.hpp"
#include "freeswing/core/units.hpp"
#include "typed.hpp"

using namespace freeswing;
using namespace freeswing::py;

void bind_lock_angle(pybind11::module_& m) {
  auto di = pyb::class_<DegradedIndices>(m, "DegradedIndices", "The three degraded indices of one configuration.");
  readonly(di, FS_FIELD(DegradedIndices, manipulability),
               FS_FIELD(DegradedIndices, condition_number),
               FS_FIELD(DegradedIndices, min_singular_value));
  typed(di);

  auto opt = pyb::class_<LockAngleOptions>(m, "LockAngleOptions", "Options of the lock-angle study (radians, metres).")
      .def_readwrite("step", &LockAngleOptions::step, "rad, sweep step")
      .def_property("range",
                    [](const LockAngleOptions& o) -> pyb::object {
                      return o.has_range ? pyb::cast(std::make_pair(o.range_lo, o.range_hi)) : pyb::none();
                    },
                    [](LockAngleOptions& o, const pyb::object& v) {
                      o.has_range = !v.is_none();
                      if (o.has_range) std::tie(o.range_lo, o.range_hi) = v.cast<std::pair<double, double>>();
                    },
                    "(lo, hi) rad, the sweep; None = the joint's limits (one turn: [-180, 180] deg when they "
                    "contain it, else [lower, lower + 360])")
      .def_property("thresholds",
                    [](const LockAngleOptions& o) -> pyb::object {
                      if (o.threshold_rule != ThresholdRule::Absolute) return pyb::none();
                      return pyb::cast(std::make_tuple(o.w_min, o.kappa_max, o.s_min));
                    },
                    [](LockAngleOptions& o, const std::optional<std::tuple<double, double, double>>& t) {
                      if (t) o.threshold_rule = ThresholdRule::Absolute, std::tie(o.w_min, o.kappa_max, o.s_min) = *t;
                      else if (o.threshold_rule == ThresholdRule::Absolute) o.threshold_rule = ThresholdRule::Relative;
                    },
                    "(w_min, kappa_max, s_min): the absolute set-B filter (the paper's 100, 9, 0.85 suit "
                    "its 17 m arm only); None (default): threshold_rule's relative rule")
      .def_property("threshold_rule", [](const LockAngleOptions& o) { return std::string(to_string(o.threshold_rule)); },
                    [](LockAngleOptions& o, const std::string& v) {
                      if (v == "relative") o.threshold_rule = ThresholdRule::Relative;
                      else if (v == "top_fraction") o.threshold_rule = ThresholdRule::TopFraction;
                      else if (v == "absolute") o.threshold_rule = ThresholdRule::Absolute;
                      else throw InputError("threshold_rule: '" + v + "' is not one of: relative, top_fraction, absolute");
                    },
                    "set B: 'relative' (default: each index within margin of set A's best), 'top_fraction' "
                    "(the best top_fraction of set A on all three) or 'absolute' (thresholds)")
      // Setting a rule's own parameter selects the rule, as a scenario's lock_angle.thresholds does.
      .def_property("margin", [](const LockAngleOptions& o) { return o.relative_margin; },
                    [](LockAngleOptions& o, double v) { o.relative_margin = v, o.threshold_rule = ThresholdRule::Relative; },
                    "the relative rule's margin: w >= (1 - m) max w, s >= (1 - m) max s, kappa <= min kappa / (1 - m); "
                    "setting it selects that rule")
      .def_readwrite("branch_margin", &LockAngleOptions::branch_margin,
                     "the relative rule's floor for the configuration at failure's branch (0 = off)")
      .def_property("top_fraction", [](const LockAngleOptions& o) { return o.top_fraction; },
                    [](LockAngleOptions& o, double v) { o.top_fraction = v, o.threshold_rule = ThresholdRule::TopFraction; },
                    "the share of set A kept as set B by the top_fraction rule (docs/defaults.md); setting it "
                    "selects that rule")
      .def_readwrite("reachable_bands", &LockAngleOptions::reachable_bands,
                     "[(lo, hi)] rad: the angles the adjustment can bring the passive joint to rest at; "
                     "empty = unknown (all reachable). Candidates outside are marked and not chosen while a "
                     "reachable angle ties")
      .def_property("ik_multistart_seeds", [](const LockAngleOptions& o) { return o.ik.multistart_seeds; },
                    [](LockAngleOptions& o, int v) { o.ik.multistart_seeds = v > 0 ? v : IkOptions{}.multistart_seeds; },
                    "locked IK of set A: multi-start seeds (0 = the solver's default)")
      .def_property("ik_sweep_samples", [](const LockAngleOptions& o) { return o.ik.sweep_samples; },
                    [](LockAngleOptions& o, int v) { o.ik.sweep_samples = v > 0 ? v : IkOptions{}.sweep_samples; },
                    "locked IK of set A: sweep samples (0 = the solver's default)")
      .def_readwrite("characteristic_length", &LockAngleOptions::char_length,
                     "m, scaling of the Jacobian's linear rows (0 = off, the paper)")
      .def_readwrite("samples", &LockAngleOptions::samples,
                     "Monte Carlo samples per candidate angle and seed (0 = 10 per 3 cells of the common grid)")
      .def_readwrite("seeds", &LockAngleOptions::seeds, "seeds for the volume spread")
      .def_readwrite("seed", &LockAngleOptions::seed)
      .def_readwrite("cell", &LockAngleOptions::cell, "m, common grid cell (0 = the arm's reach / 25)")
      .def_readwrite("tie_sigma", &LockAngleOptions::tie_sigma, "candidates within this many spreads of the best tie")
      .def_property("choose", [](const LockAngleOptions& o) { return std::string(to_string(o.choose)); },
                    [](LockAngleOptions& o, const std::string& v) { o.choose = parse_choose_rule(v); },
                    "among the tied angles: 'nearest' (least joint motion from the post-brake estimate, then "
                    "IKPI) or 'ikpi' (IKPI first)")
      .def_readwrite("ikpi_samples", &LockAngleOptions::ikpi_samples, "samples of the tie-break's IKPI normalization")
      .def_readwrite("converge", &LockAngleOptions::converge, "double the samples until the best volume is stable")
      .def_readwrite("converge_tol", &LockAngleOptions::converge_tol, "relative")
      .def_readwrite("max_samples", &LockAngleOptions::max_samples)
      .def_readwrite("memory_cap_bytes", &LockAngleOptions::memory_cap_bytes);
  typed_options<LockAngleOptions>(opt, {"step", "range", "thresholds", "samples", "seeds", "cell"});
  with_json<LockAngleOptions>(opt);

  auto conf = pyb::class_<LockConfiguration>(m, "LockConfiguration", "A member of set A: an IK solution at one swept angle.");
  readonly(conf, FS_FIELD(LockConfiguration, angle_index, "into LockAngleResult.angles"),
                 FS_FIELD(LockConfiguration, q, "rad, the full configuration"),
                 FS_FIELD(LockConfiguration, continuum, "a self-motion continuum at this angle, counted once: q is its sample nearest the configuration at failure (docs/method.md)"),
                 FS_FIELD(LockConfiguration, family_samples, "IK samples this member stands for (1: an isolated solution)"),
                 FS_FIELD(LockConfiguration, indices),
                 FS_FIELD(LockConfiguration, in_b, "passes the thresholds (set B)"),
                 FS_FIELD(LockConfiguration, collides, "against the study's collision world"),
                 FS_FIELD(LockConfiguration, ikpi, "IKPI (NaN except for the B members of tied angles)"),
                 FS_FIELD(LockConfiguration, motion, "rad, joint motion from the post-brake configuration (likewise)"),
                 FS_FIELD(LockConfiguration, time, "s, the healthy joints' synchronised move over that motion (likewise)"),
                 FS_FIELD(LockConfiguration, pareto, "in the choice's Pareto set"));
  typed(conf, {"angle_index", "in_b"});

  auto cand = pyb::class_<LockCandidate>(m, "LockCandidate", "A member of set C: an angle and its degraded-workspace volume.");
  readonly(cand, FS_FIELD(LockCandidate, angle, "rad"),
                 FS_FIELD(LockCandidate, angle_deg, "deg, the sweep grid's own value"),
                 FS_FIELD(LockCandidate, reachable, "inside the reachable bands (or none given)"),
                 FS_FIELD(LockCandidate, volumes, "m^3 per seed"),
                 FS_FIELD(LockCandidate, volume, "m^3, mean over seeds"),
                 FS_FIELD(LockCandidate, volume_std, "m^3, sample std over seeds"),
                 FS_FIELD(LockCandidate, configurations, "indices into set_a of its B members"),
                 FS_FIELD(LockCandidate, best_ikpi, "of its B members (tied candidates)"),
                 FS_FIELD(LockCandidate, best_configuration, "index into set_a"),
                 FS_FIELD(LockCandidate, tied, "within tie_sigma spreads of the best volume"));
  typed(cand, {"angle", "volume", "volume_std", "tied"});

  auto conv = pyb::class_<ConvergencePoint>(m, "ConvergencePoint", "The leading candidate at one sample count.");
  readonly(conv, FS_FIELD(ConvergencePoint, samples),
                 FS_FIELD(ConvergencePoint, best_volume, "m^3"),
                 FS_FIELD(ConvergencePoint, best_angle, "rad"));
  typed(conv);

  auto res = pyb::class_<LockAngleResult>(m, "LockAngleResult", "The lock-angle study's answer (radians).");
  readonly(res, FS_FIELD(LockAngleResult, ok),
                FS_FIELD(LockAngleResult, message, "why no angle qualifies, when not ok"));
  res.def_property_readonly("failed_joint", [](const LockAngleResult& r) { return "J" + std::to_string(r.locked + 1); });
  readonly(res, FS_FIELD(LockAngleResult, locked, "0-based index of the failed joint"),
                FS_FIELD(LockAngleResult, angles, "rad, the sweep"),
                FS_FIELD(LockAngleResult, angles_deg, "deg, the sweep grid's own values"),
                FS_FIELD(LockAngleResult, branch_added, "members of set B the configuration at failure's branch added (relative rule)"),
                FS_FIELD(LockAngleResult, pareto, "indices into set_a: the choice's Pareto set"),
                FS_FIELD(LockAngleResult, reachable_bands_given, "the study was given reachable bands (its candidates' `reachable` then says something)"),
                FS_FIELD(LockAngleResult, chose_unreachable, "no reachable angle tied: the winner is outside the reachable bands"),
                FS_FIELD(LockAngleResult, set_a, "set A (a copy: read it once)"),
                FS_FIELD(LockAngleResult, set_a_count),
                FS_FIELD(LockAngleResult, set_b_count),
                FS_FIELD(LockAngleResult, set_c_count),
                FS_FIELD(LockAngleResult, set_a_families, "members of set A that are self-motion continua (each counted once)"),
                FS_FIELD(LockAngleResult, set_a_samples, "IK solutions before each continuum was counted once"),
                FS_FIELD(LockAngleResult, set_a_colliding, "members of set A that collide"),
                FS_FIELD(LockAngleResult, set_b_colliding, "of those, how many passed the thresholds"));
  res.def_property_readonly("threshold_rule", [](const LockAngleResult& r) {
             return std::string(to_string(r.threshold_rule)); })
      .def_property_readonly("thresholds", [](const LockAngleResult& r) {
             return std::make_tuple(r.w_min, r.kappa_max, r.s_min); },
             "(w_min, kappa_max, s_min) that made set B: the given ones, or those the rule found");
  readonly(res, FS_FIELD(LockAngleResult, top_fraction, "the top_fraction rule's share of set A (else NaN)"),
                FS_FIELD(LockAngleResult, relative_margin, "the relative rule's margin (else NaN)"),
                FS_FIELD(LockAngleResult, candidates, "set C, in sweep order"),
                FS_FIELD(LockAngleResult, samples, "per candidate and seed (after convergence)"),
                FS_FIELD(LockAngleResult, seeds),
                FS_FIELD(LockAngleResult, best, "index into candidates (-1 when not ok)"),
                FS_FIELD(LockAngleResult, best_angle, "rad"));
  res.def_readonly("best_configuration", &LockAngleResult::best_q, "rad")
      .def_property_readonly("choose", [](const LockAngleResult& r) { return std::string(to_string(r.rule)); },
                             "the rule that chose among the tied angles")
      .def_readonly("best_configuration_index", &LockAngleResult::best_configuration, "index into set_a: the winner")
      .def_readonly("other_rule_configuration_index", &LockAngleResult::other_rule_configuration,
                     "index into set_a: the other rule's winner");
  readonly(res, FS_FIELD(LockAngleResult, from_braked, "the motion is from the actual post-brake configuration"),
                FS_FIELD(LockAngleResult, motion_from, "rad, the configuration the motion is measured from"));
  res.def_property_readonly("best_indices", [](const LockAngleResult& r) -> pyb::object {
             if (!r.ok || r.best_configuration < 0) return pyb::none();
             return pyb::cast(r.set_a[r.best_configuration].indices); }, "the winner's degraded indices (None when not ok)")
      .def_property_readonly("best_angle_deg", [](const LockAngleResult& r) {
             return r.ok && r.best >= 0 ? r.candidates[r.best].angle_deg : rad_to_deg(r.best_angle); },
             "deg, the sweep grid's own value")
      .def_property_readonly("best_configuration_deg",
                             [](const LockAngleResult& r) { return Eigen::VectorXd(r.best_q * kDegPerRad); })
      .def_readonly("convergence", &LockAngleResult::convergence)
      .def("grid_deg", [](const LockAngleResult& r, double angle) { return grid_deg(r, angle); }, pyb::arg("angle"),
           "deg of an angle (rad) as the summary writes it: the sweep grid's own value for a grid angle")
      .def_readonly("best_by_w", &LockAngleResult::best_by_w, "index into set_a of the best manipulability")
      .def_readonly("best_by_kappa", &LockAngleResult::best_by_kappa, "… of the best condition number")
      .def_readonly("best_by_s", &LockAngleResult::best_by_s, "… of the best minimum singular value")
      .def_readonly("time_ik", &LockAngleResult::time_ik, "s")
      .def_readonly("time_volume", &LockAngleResult::time_volume, "s")
      .def_readonly("time_total", &LockAngleResult::time_total, "s");
  readonly_view(res, "grid", &LockAngleResult::grid, "the common grid of the volumes (read-only)");
  typed(res, {"ok", "failed_joint", "best_angle", "set_a_count", "set_b_count", "set_c_count", "samples"});
  with_json<LockAngleResult>(res);

  m.def(
      "lock_angle_study",
      [](const Robot& r, const pyb::object& failed_joint, const pyb::object& pose_obj,
         const Eigen::VectorXd& q_failure, const pyb::object& options, const pyb::object& progress, const pyb::object& collision_obj,
         const pyb::kwargs& kw) {
        const int joint = one_joint(r, failed_joint);
        const Frame pose = pose_arg(pose_obj);
        LockAngleOptions o = options_from<LockAngleOptions>(options, kw, "lock_angle_study");
        o.collision = world_arg(collision_obj, r);
        o.progress = progress_arg(progress);
        pyb::gil_scoped_release nogil;
        return lock_angle_study(r, joint, pose, q_failure, o);
      },
      pyb::arg("robot"), pyb::arg("failed_joint"), pyb::arg("pose"), pyb::arg("q_failure"),
      pyb::arg("options") = pyb::none(), pyb::arg("progress") = pyb::none(), pyb::arg("collision") = pyb::none(),
      "The lock-angle study (docs/method.md §3, radians). options: a LockAngleOptions; keywords "
      "override its fields (an unknown name refused, naming the known ones; samples / cell 0: the "
      "arm's defaults, docs/defaults.md; choose: 'nearest' or 'ikpi'). "
      "collision: a CollisionWorld (its colliding members of set A leave set B). Returns a "
      "LockAngleResult; ok=False with a message when no angle qualifies.");
}
