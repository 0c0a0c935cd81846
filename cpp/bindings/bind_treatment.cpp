// The whole treatment (issue 8): the same C++ pipeline as the app; Python adds figures and HTML.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "freeswing/pipeline/treatment_report.hpp"
#include "bindings.hpp"

namespace freeswing::py {
pyb::dict lock_result_dict(const Robot& r, const LockAngleResult& R, int seeds);
}

using namespace freeswing;
using namespace freeswing::py;

void bind_treatment(pybind11::module_& m) {
  m.def(
      "check_scenario",
      [](const std::string& scenario_path, const std::string& data_dir) {
        check_scenario(load_scenario(scenario_path, data_dir));
      },
      pyb::arg("scenario"), pyb::arg("data_dir") = "",
      "Read a scenario and make every check the treatment makes before its work (robot file, "
      "joint, configuration, caps, map size, dynamics model); raises InputError naming the file "
      "and the field.");
  m.def(
      "treat",
      [](const std::string& scenario_path, const std::string& data_dir, const pyb::object& progress,
         const std::string& choose, double memory_budget_bytes) {
        const Scenario s = load_scenario(scenario_path, data_dir);
        TreatmentOptions o;
        if (!choose.empty()) parse_choose_rule(choose);  // InputError names the choices
        o.choose = choose;
        if (memory_budget_bytes > 0) o.memory_budget_bytes = memory_budget_bytes;
        if (!progress.is_none())
          o.progress = [progress](const char* st, double f) {
            pyb::gil_scoped_acquire gil;
            progress(st, f);
          };
        TreatmentResult R;
        {
          pyb::gil_scoped_release nogil;
          R = treat(s, o);
        }
        const Robot robot = Robot::from_file(s.robot_path, s.robot_chain);
        pyb::dict d;
        d["summary_json"] = treatment_summary_json(s, R);
        d["robot_path"] = s.robot_path;
        d["robot_base_link"] = s.robot_chain.base_link.empty() ? pyb::none() : pyb::cast(s.robot_chain.base_link);
        d["robot_tip_link"] = s.robot_chain.tip_link.empty() ? pyb::none() : pyb::cast(s.robot_chain.tip_link);
        pyb::dict csv;
        for (const auto& f : treatment_series_csv(robot, R)) csv[pyb::str(f.name)] = f.text;
        d["csv"] = csv;
        d["lock"] = lock_result_dict(robot, R.lock, s.lock_angle.seeds);
        if (R.map.grid.size() > 0) {
          pyb::dict mp;
          mp["origin"] = R.map.grid.origin;
          mp["cell"] = R.map.grid.cell;
          mp["ikpi"] = grid_array(R.map.ikpi, R.map.grid);
          mp["count"] = grid_array(R.map.count, R.map.grid);
          mp["manipulability"] = grid_array(R.map.manipulability, R.map.grid);
          mp["condition_number"] = grid_array(R.map.condition_number, R.map.grid);
          mp["min_singular_value"] = grid_array(R.map.min_singular_value, R.map.grid);
          if (!R.map.collision.empty()) mp["collision"] = grid_array(R.map.collision, R.map.grid);
          // fixed-attitude-branch: one layer per joint, the cell's branch configuration (rad).
          const int nj = R.map.joints;
          for (int i = 0; i < nj && !R.map.branch_q.empty(); ++i) {
            std::vector<float> layer(R.map.grid.size());
            for (std::int64_t c = 0; c < R.map.grid.size(); ++c) layer[c] = R.map.branch_q[c * nj + i];
            mp[("branch_q" + std::to_string(i + 1)).c_str()] = grid_array(layer, R.map.grid);
          }
          d["map"] = mp;
        }
        return d;
      },
      pyb::arg("scenario"), pyb::arg("data_dir") = "", pyb::arg("progress") = pyb::none(),
      pyb::arg("choose") = "", pyb::arg("memory_budget_bytes") = 0.0,
      "Run the whole failure treatment of a scenario file. Returns the summary JSON text, the CSV "
      "series, the lock-angle study and the map layers (for figures).");
}
