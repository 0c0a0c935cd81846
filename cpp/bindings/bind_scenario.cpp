// Scenario files: parsed and validated in C++ (shared with the compiled app), handed to Python
// as a nested dict (angles in radians, as inside the library).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <tuple>

#include "arrays.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/pipeline/scenario.hpp"
#include "bindings.hpp"

using namespace freeswing;
using namespace freeswing::py;

namespace {
pyb::object opt(const std::optional<double>& v) { return v ? pyb::cast(*v) : pyb::none(); }

pyb::dict scenario_dict(const Scenario& s) {
        // A dict on purpose: the scenario file's own sections and keys, validated and with defaults
        // filled (an echo of the YAML for scripts), not a result; the stages take typed options.
        pyb::dict d;
        d["path"] = s.path;
        d["name"] = s.name;
        d["description"] = s.description;
        d["robot_path"] = s.robot_path;
        d["robot_base_link"] = s.robot_chain.base_link.empty() ? pyb::none() : pyb::cast(s.robot_chain.base_link);
        d["robot_tip_link"] = s.robot_chain.tip_link.empty() ? pyb::none() : pyb::cast(s.robot_chain.tip_link);
        d["failed_joint"] = s.failed_joint;
        d["q_at_failure"] = s.q_at_failure;
        d["dq_at_failure"] = s.dq_at_failure;
        d["seed"] = s.seed;
        d["gravity"] = s.gravity ? pyb::cast(Eigen::Vector3d(*s.gravity)) : pyb::none();
        pyb::dict lim;
        lim["max_velocity"] = s.limits.max_velocity;
        lim["max_acceleration"] = s.limits.max_acceleration;
        lim["brake_torque"] = s.limits.brake_torque;  // N m
        d["limits"] = lim;
        pyb::dict la;
        la["step"] = s.lock_angle.step;
        la["range"] = s.lock_angle.range ? pyb::cast(*s.lock_angle.range) : pyb::none();
        la["thresholds"] = s.lock_angle.absolute_thresholds
                               ? pyb::object(pyb::make_tuple(s.lock_angle.w_min, s.lock_angle.kappa_max, s.lock_angle.s_min))
                               : pyb::object(pyb::none());
        la["top_fraction"] = s.lock_angle.top_fraction;
        la["margin"] = s.lock_angle.margin;
        la["threshold_rule"] = to_string(s.lock_angle.absolute_thresholds ? ThresholdRule::Absolute : s.lock_angle.threshold_rule);
        la["converge"] = s.lock_angle.converge;
        la["samples"] = s.lock_angle.samples;
        la["seeds"] = s.lock_angle.seeds;
        la["cell"] = s.lock_angle.cell;
        la["characteristic_length"] = s.lock_angle.characteristic_length;
        la["choose"] = s.lock_angle.choose;
        d["lock_angle"] = la;
        pyb::dict ik;
        ik["multistart_seeds"] = s.ik.multistart_seeds;
        ik["sweep_samples"] = s.ik.sweep_samples;
        d["ik"] = ik;
        pyb::dict ad;
        ad["controller"] = s.adjustment.controller;
        ad["omega_n"] = opt(s.adjustment.omega_n);
        ad["zeta"] = opt(s.adjustment.zeta);
        ad["friction"] = opt(s.adjustment.friction);
        ad["dt"] = s.adjustment.dt;
        ad["t_max"] = s.adjustment.t_max;
        ad["max_ee_excursion_m"] = opt(s.adjustment.max_ee_excursion_m);
        ad["params"] = s.adjustment.params;
        ad["active"] = s.adjustment.active;
        ad["brake"] = s.adjustment.brake;
        ad["rechoices"] = s.adjustment.rechoices;
        d["adjustment"] = ad;
        pyb::dict mp;
        mp["mode"] = s.map.mode;
        mp["cell"] = s.map.cell;
        mp["box"] = s.map.box ? pyb::cast(Eigen::VectorXd(*s.map.box)) : pyb::none();
        mp["samples"] = s.map.samples;
        mp["kappa_scale"] = s.map.kappa_scale;
        pyb::dict br;
        br["max_step"] = s.map.branch_max_step;
        br["start_step"] = s.map.branch_start_step;
        br["start_attitude_step"] = s.map.branch_start_attitude_step;
        br["start_joint_step"] = s.map.branch_start_joint_step;
        mp["branch"] = br;
        d["map"] = mp;
        pyb::dict pl;
        pl["planner"] = s.planning.planner;
        pl["compare_with"] = s.planning.compare_with;
        pl["r"] = s.planning.r;
        pl["u_min"] = s.planning.u_min;
        pl["reduce"] = s.planning.reduce;
        pl["corner_cutting"] = s.planning.corner_cutting;
        pyb::list tasks;
        for (const auto& t : s.planning.tasks) {
          pyb::dict td;
          td["name"] = t.name;
          td["start"] = t.start ? pyb::cast(Eigen::Vector3d(*t.start)) : pyb::none();
          td["goal"] = t.goal;
          tasks.append(td);
        }
        pl["tasks"] = tasks;
        d["planning"] = pl;
        pyb::dict tr;
        tr["ds"] = s.trajectory.ds;
        tr["dt"] = s.trajectory.dt;
        tr["path_tolerance"] = s.trajectory.path_tolerance;
        d["trajectory"] = tr;
        return d;
}
}  // namespace

std::vector<AtlasLayer> atlas_layers(const std::vector<std::tuple<std::string, std::string, std::string>>& layers) {
  std::vector<AtlasLayer> out;
  for (const auto& [path, text, kind] : layers) {
    if (kind != "atlas" && kind != "tasks")
      throw InputError("atlas layer " + path + ": kind '" + kind + "' is not one of: atlas, tasks");
    out.push_back({path, text, kind == "tasks" ? AtlasLayerKind::Tasks : AtlasLayerKind::Atlas});
  }
  return out;
}

void bind_scenario(pybind11::module_& m) {
  m.def(
      "redundancy_refusal",
      [](const Robot& r, const pybind11::object& failed_joint) { return redundancy_refusal(r, one_joint(r, failed_joint)); },
      pybind11::arg("robot"), pybind11::arg("failed_joint"),
      "Why the arm cannot keep a 6-DOF end-effector pose with this joint locked (not 6 joints left, or their "
      "Jacobian of rank < 6 everywhere), or '' (treat refuses such a scenario; so does lock-angle).");
  m.def(
      "load_atlas",
      [](const std::vector<std::tuple<std::string, std::string, std::string>>& layers,
         const std::filesystem::path& data_dir, const std::string& robot_file) {
        const AtlasFile a = load_atlas(atlas_layers(layers), data_dir.string(), robot_file);
        pyb::dict d = scenario_dict(a.scenario);
        d["mission"] = a.mission.empty() ? pyb::none() : pyb::cast(a.mission);
        d["out"] = a.out.empty() ? pyb::none() : pyb::cast(a.out);
        d["joints"] = a.joints.empty() ? pyb::none() : pyb::cast(a.joints);
        return d;
      },
      pyb::arg("layers"), pyb::arg("data_dir") = "", pyb::arg("robot_file") = "",
      "Read an atlas's layers [(path, text, kind)], each over the one before: kind 'atlas' (an "
      "atlas file: a scenario without the state at failure, plus mission, joints, out) or 'tasks' "
      "(tasks, planning, map); text '' reads path. The same reader, fields, caps and messages as "
      "load_scenario. Returns load_scenario's dict plus mission, out and joints (None: not given).");
  m.def(
      "load_scenario",
      [](const std::filesystem::path& path, const std::filesystem::path& data_dir) {
        return scenario_dict(load_scenario(path.string(), data_dir.string()));
      },
      pyb::arg("path"), pyb::arg("data_dir") = "",
      "Load and validate a scenario YAML file; errors name the field. Returns a nested dict.");
}
