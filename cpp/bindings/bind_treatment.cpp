// The whole treatment: the same C++ pipeline as the app, with its result as typed classes (Python
// adds figures and HTML; the summary and the CSV series are the core's serialisers).
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <tuple>

#include "arrays.hpp"
#include "bindings.hpp"
#include "py_collision_world.hpp"
#include "freeswing/pipeline/summary_reader.hpp"
#include "freeswing/pipeline/treatment_report.hpp"
#include "typed.hpp"

using namespace freeswing;
using namespace freeswing::py;

// bind_scenario.cpp: the atlas layers [(path, text, kind)] of load_atlas.
std::vector<AtlasLayer> atlas_layers(const std::vector<std::tuple<std::string, std::string, std::string>>& layers);

namespace {

// An obstacle as a drawing description, on purpose a dict: the same keys and numbers as
// summary.json's collision.obstacles (collision_json.cpp), which the plots take from a file too.
pyb::dict obstacle_drawing(const Obstacle& o) {
  const Shape& sh = o.shape;
  pyb::dict d;
  d["name"] = o.name;
  d["kind"] = sh.kind_name();
  const Eigen::Vector3d c = sh.pose.translation();
  d["center"] = std::vector<double>{c.x(), c.y(), c.z()};
  std::vector<std::vector<double>> R;
  for (int i = 0; i < 3; ++i) R.push_back({sh.pose(i, 0), sh.pose(i, 1), sh.pose(i, 2)});
  d["rotation"] = R;
  if (sh.kind == Shape::Kind::Box) d["size"] = std::vector<double>{sh.size.x(), sh.size.y(), sh.size.z()};
  if (sh.kind != Shape::Kind::Box && sh.kind != Shape::Kind::Mesh) d["radius"] = sh.radius;
  if (sh.kind == Shape::Kind::Cylinder || sh.kind == Shape::Kind::Capsule) d["length"] = sh.length;
  if (sh.kind == Shape::Kind::Mesh) {
    d["file"] = sh.source;
    d["triangles"] = static_cast<long long>(sh.triangles.size());
  }
  Eigen::Vector3d lo, hi;
  sh.bounds(lo, hi);
  d["bounds"] = std::vector<double>{lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
  return d;
}

}  // namespace

void bind_treatment(pybind11::module_& m) {
  m.def(
      "check_scenario",
      [](const std::filesystem::path& scenario_path, const std::filesystem::path& data_dir) {
        check_scenario(load_scenario(scenario_path.string(), data_dir.string()));
      },
      pyb::arg("scenario"), pyb::arg("data_dir") = "",
      "Read a scenario and make every check the treatment makes before its work (robot file, "
      "joint, configuration, caps, map size, dynamics model); raises InputError naming the file "
      "and the field.");
  pyb::enum_<Outcome>(m, "Outcome", "How a treatment ended (bad input is an InputError, not an outcome).")
      .value("done", Outcome::Done, "every stage asked for succeeded")
      .value("infeasible", Outcome::Infeasible, "a well-formed problem without a solution (exit status 3)");
  pyb::enum_<Stage>(m, "Stage", "A stage of the treatment, in order.")
      .value("state_at_failure", Stage::StateAtFailure, "the configuration at failure already collides")
      .value("lock_angle", Stage::LockAngle)
      .value("adjustment", Stage::Adjustment, "the underactuated adjustment of the passive joint")
      .value("healthy", Stage::Healthy, "the healthy-joint stage")
      .value("map", Stage::Map)
      .value("planning", Stage::Planning)
      .value("trajectory", Stage::Trajectory);
  auto task = pyb::class_<TaskResult>(m, "TaskResult", "One planning task of a treatment: its paths and trajectory.");
  readonly(task, FS_FIELD(TaskResult, name),
                 FS_FIELD(TaskResult, start, "m"),
                 FS_FIELD(TaskResult, goal, "m"),
                 FS_FIELD(TaskResult, main, "the scenario's planner (after reduction if asked)"),
                 FS_FIELD(TaskResult, main_raw, "the same before reduction"),
                 FS_FIELD(TaskResult, compare, "the comparison planners (not reduced)"),
                 FS_FIELD(TaskResult, trajectory, "along `main`"),
                 FS_FIELD(TaskResult, collision, "the trajectory's motion check (ok when nothing is checked)"),
                 FS_FIELD(TaskResult, collision_pair, "the pair it met, when it collides"),
                 FS_FIELD(TaskResult, ok),
                 FS_FIELD(TaskResult, message));
  typed(task, {"name", "ok", "main", "trajectory"});

  using Collision = TreatmentResult::Collision;
  auto col = pyb::class_<Collision>(m, "TreatmentCollision", "What a treatment checked for collisions and what each motion met.");
  readonly(col, FS_FIELD(Collision, active, "robot shapes and something to check them against"));
  col.def_property_readonly("obstacles", [](const Collision& c) {
             std::vector<std::string> v;
             for (const auto& o : c.obstacles) v.push_back(o.name);
             return v; }, "the obstacles' names (their shapes: summary_json()'s collision.obstacles)")
      .def_property_readonly("obstacle_shapes", [](const Collision& c) {
             pyb::list l;
             for (const auto& o : c.obstacles) l.append(obstacle_drawing(o));
             return l; }, "the obstacles as summary.json's collision.obstacles lists them (dicts: name, kind, "
                          "center, rotation, size / radius / length, bounds; the form the plots draw)")
      .def_readonly("self_pairs", &Collision::self_pairs)
      .def_readonly("clearance", &Collision::clearance, "m")
      .def_readonly("at_failure", &Collision::at_failure, "the configuration at failure already collides")
      .def_readonly("at_failure_pair", &Collision::at_failure_pair)
      .def_readonly("passive", &Collision::passive, "the underactuated stage's motion check")
      .def_readonly("healthy", &Collision::healthy, "the healthy-joint stage's motion check")
      .def_readonly("passive_pair", &Collision::passive_pair)
      .def_readonly("healthy_pair", &Collision::healthy_pair)
      .def_readonly("warnings", &Collision::warnings);
  typed(col, {"active", "obstacles", "at_failure", "warnings"});

  auto res = pyb::class_<TreatmentResult>(m, "TreatmentResult", "The whole treatment of a scenario (radians).");
  readonly(res, FS_FIELD(TreatmentResult, status, "exit status: 0 done, 3 infeasible"),
                FS_FIELD(TreatmentResult, message, "the reason, when infeasible"),
                FS_FIELD(TreatmentResult, outcome, "Outcome: done or infeasible (status said as an enum)"),
                FS_FIELD(TreatmentResult, stage, "Stage: the stage that decided the outcome (done: the last one run)"));
  res.def_property_readonly("scenario_name", [](const TreatmentResult& r) { return r.scenario.name; },
                             "the scenario's name (its file's `name`)");
  readonly(res, FS_FIELD(TreatmentResult, robot_name));
  res.def_property_readonly("robot_path", [](const TreatmentResult& r) { return r.scenario.robot_path; })
      .def_property_readonly("failed_joint", [](const TreatmentResult& r) { return "J" + std::to_string(r.failed + 1); })
      .def_property_readonly("pose_at_failure", [](const TreatmentResult& r) { return r.pose_at_failure.matrix(); }, "(4, 4)")
      .def_property_readonly("q_at_failure", [](const TreatmentResult& r) { return r.scenario.q_at_failure; },
                             "rad, the configuration at failure")
      .def_property_readonly("planning_r", [](const TreatmentResult& r) { return r.scenario.planning.r; },
                             "the planners' IKPI weight r (every task's)")
      .def_property_readonly("u_min", [](const TreatmentResult& r) { return r.scenario.planning.u_min; },
                             "the planners' IKPI floor U_min (every task's)")
      .def_property_readonly("reduce", [](const TreatmentResult& r) { return r.scenario.planning.reduce; },
                             "every task's main path is point-reduced");
  readonly(res, FS_FIELD(TreatmentResult, lock),
                FS_FIELD(TreatmentResult, lock_note, "why the lock angle differs from the study's choice"),
                FS_FIELD(TreatmentResult, unrestricted_best_angle, "rad"),
                FS_FIELD(TreatmentResult, reach, "m, arm_reach: the scale of the arm's defaults"),
                FS_FIELD(TreatmentResult, reach_lo, "rad, the passive joint's reachable settling range (low)"),
                FS_FIELD(TreatmentResult, reach_hi, "rad, ... (high)"),
                FS_FIELD(TreatmentResult, gravity, "m/s^2, base frame (zero in orbit)"),
                FS_FIELD(TreatmentResult, active_joint),
                FS_FIELD(TreatmentResult, axis_relation),
                FS_FIELD(TreatmentResult, adjustment, "both adjustment stages"),
                FS_FIELD(TreatmentResult, max_ee_excursion, "m, the scenario's bound on the healthy-joint stage"),
                FS_FIELD(TreatmentResult, q_final, "rad, after the healthy stage"),
                FS_FIELD(TreatmentResult, lock_angle, "rad, where the passive joint was braked"),
                FS_FIELD(TreatmentResult, map),
                FS_FIELD(TreatmentResult, collision),
                FS_FIELD(TreatmentResult, tasks),
                FS_FIELD(TreatmentResult, stage_times, "[(stage, s)]"));
  res.def("summary_json", [](const TreatmentResult& r, const std::vector<std::pair<std::string, double>>& after_total) {
             return treatment_summary_json(r.scenario, r, after_total); }, pyb::arg("after_total") = std::vector<std::pair<std::string, double>>{},
           "summary.json's text (the same the compiled app writes); after_total: [(name, s)] of stage "
           "times measured outside the pipeline, written after stage_times_s.total.")
      .def("robot", [](const TreatmentResult& r) { return Robot::from_file(r.scenario.robot_path, r.scenario.robot_chain); },
           "The treated robot, loaded again from its file (and URDF chain).")
      .def("series_csv", [](const TreatmentResult& r) {
             const Robot robot = Robot::from_file(r.scenario.robot_path, r.scenario.robot_chain);
             std::vector<std::pair<std::string, std::string>> v;
             for (const auto& f : treatment_series_csv(robot, r)) v.emplace_back(f.name, f.text);
             return v;
           }, "The CSV files' (name, text), as the app writes them.")
      .def("tables", [](const TreatmentResult& r) {
             return treatment_series(Robot::from_file(r.scenario.robot_path, r.scenario.robot_chain), r);
           }, "The same series as tables (SeriesTable: the files' names and columns, units in the column names).")
      .def_property_readonly("robot_base_link", [](const TreatmentResult& r) -> pyb::object {
             const auto& b = r.scenario.robot_chain.base_link;
             return b.empty() ? pyb::none() : pyb::cast(b); })
      .def_property_readonly("robot_tip_link", [](const TreatmentResult& r) -> pyb::object {
             const auto& b = r.scenario.robot_chain.tip_link;
             return b.empty() ? pyb::none() : pyb::cast(b); });
  readonly_view(res, "limits", &TreatmentResult::limits, "every commanded motion's limits (read-only)");
  typed(res, {"status", "failed_joint", "lock_angle", "message"});

  auto sf = pyb::class_<SummaryFile>(m, "SummaryFile", "summary.json read back (read_summary): the typed result and what the file does not hold.");
  readonly(sf, FS_FIELD(SummaryFile, result, "the TreatmentResult: every field summary.json holds"),
               FS_FIELD(SummaryFile, after_total, "[(stage, s)] written after stage_times_s.total (figures, pipeline_python_call)"),
               FS_FIELD(SummaryFile, absent, "what the result lacks because the file does not hold it (\"adjustment\", \"map\", the series, ...)"));
  m.def("read_summary", [](const std::filesystem::path& path) { return read_summary(path.string()); }, pyb::arg("path"),
        "summary.json read back into a TreatmentResult (SummaryFile: .result, .absent, .after_total); InputError "
        "naming the file and the field for a malformed file or another summary_version.");
  m.def("parse_summary", &parse_summary, pyb::arg("text"), pyb::arg("where") = "summary.json",
        "read_summary from summary.json's text (where: its name in errors).");

  pyb::enum_<StopAfter>(m, "StopAfter", "The last stage treat() runs.")
      .value("study", StopAfter::Study, "the lock-angle study")
      .value("adjustment", StopAfter::Adjustment, "both adjustment stages")
      .value("plan", StopAfter::Plan, "the map and every task's path")
      .value("trajectory", StopAfter::Trajectory, "everything (the default)");
  m.def(
      "check_atlas_state",
      [](const std::vector<std::tuple<std::string, std::string, std::string>>& layers,
         const std::filesystem::path& data_dir, const std::string& robot_file, const std::string& failed_joint,
         const Eigen::VectorXd& q, const Eigen::VectorXd& dq, std::uint64_t seed) {
        check_scenario(atlas_state_scenario(load_atlas(atlas_layers(layers), data_dir.string(), robot_file),
                                            failed_joint, q, dq, seed));
      },
      pyb::arg("layers"), pyb::arg("data_dir"), pyb::arg("robot_file"), pyb::arg("failed_joint"),
      pyb::arg("q"), pyb::arg("dq"), pyb::arg("seed"),
      "The checks treat_atlas_state's treatment makes before any stage's work (check_scenario), "
      "for one state: InputError naming the file and the field.");
  m.def(
      "treat_atlas_state",
      [](const std::vector<std::tuple<std::string, std::string, std::string>>& layers,
         const std::filesystem::path& data_dir, const std::string& robot_file, const std::string& failed_joint,
         const Eigen::VectorXd& q, const Eigen::VectorXd& dq, std::uint64_t seed, StopAfter stop_after) {
        const AtlasFile a = load_atlas(atlas_layers(layers), data_dir.string(), robot_file);
        Scenario s = atlas_state_scenario(a, failed_joint, q, dq, seed);
        s.planning.compare_with.clear();  // a row reports the main planner's path only
        TreatmentOptions o;
        // Without tasks there is nothing to map or plan for.
        o.stop_after = s.planning.tasks.empty() ? std::min(stop_after, StopAfter::Adjustment) : stop_after;
        pyb::gil_scoped_release nogil;
        return treat(s, o);
      },
      pyb::arg("layers"), pyb::arg("data_dir"), pyb::arg("robot_file"), pyb::arg("failed_joint"),
      pyb::arg("q"), pyb::arg("dq"), pyb::arg("seed"), pyb::arg_v("stop_after", StopAfter::Plan, "StopAfter.plan"),
      "One atlas row: the treatment of the atlas's scenario (load_atlas's layers) at one state "
      "(failed joint, q, dq in rad, rad/s; the row's seed), up to stop_after (without tasks: up to "
      "the adjustment). Returns a TreatmentResult.");
  m.def(
      "treat",
      [](const std::filesystem::path& scenario_path, const std::filesystem::path& data_dir, const pyb::object& progress,
         const std::string& choose, double memory_budget_bytes, StopAfter stop_after) {
        const Scenario s = load_scenario(scenario_path.string(), data_dir.string());
        TreatmentOptions o;
        o.stop_after = stop_after;
        if (!choose.empty()) parse_choose_rule(choose);  // InputError names the choices
        o.choose = choose;
        if (memory_budget_bytes > 0) o.memory_budget_bytes = memory_budget_bytes;
        o.progress = progress_arg(progress);
        pyb::gil_scoped_release nogil;
        return treat(s, o);
      },
      pyb::arg("scenario"), pyb::arg("data_dir") = "", pyb::arg("progress") = pyb::none(),
      pyb::arg("choose") = "", pyb::arg("memory_budget_bytes") = 0.0,
      pyb::arg_v("stop_after", StopAfter::Trajectory, "StopAfter.trajectory"),
      "Run the whole failure treatment of a scenario file. choose: '' (the scenario's), 'nearest' or "
      "'ikpi' (the rule among tied lock angles). memory_budget_bytes: the run's one memory budget "
      "(0 = the default: 2 GiB or half the physical memory). stop_after: the last stage (StopAfter). "
      "Returns a TreatmentResult.");
}
