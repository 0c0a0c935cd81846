// A run's output folder written as one unit (OutputRun), and the caps on work and memory.
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "freeswing/core/caps.hpp"
#include "freeswing/core/output_run.hpp"
#include "typed.hpp"

using namespace freeswing;
using namespace freeswing::py;

void bind_output(pybind11::module_& m) {
  auto me = pyb::class_<ManifestEntry>(m, "ManifestEntry", "A file of a committed run, as manifest.json lists it.")
      .def_readonly("name", &ManifestEntry::name, "path inside the run, '/'-separated")
      .def_readonly("size", &ManifestEntry::size, "bytes")
      .def_readonly("sha256", &ManifestEntry::sha256, "lower-case hex");
  typed(me, {"name", "size"});

  pyb::class_<OutputRun>(m, "OutputRun",
                         "An output folder written as one unit: files go under `staging`, commit() "
                         "writes manifest.json (size and sha256 of every file, the scenario, the "
                         "version) and swaps the run into place (see output_run.hpp). A context "
                         "manager: leaving the block without commit() deletes the staging folder.")
      .def(pyb::init([](const std::filesystem::path& target, const std::string& tool, const std::string& argname,
                        bool amend) { return std::make_unique<OutputRun>(target.string(), tool, argname, amend); }),
           pyb::arg("target"),
           pyb::arg("tool"), pyb::arg("argname") = "--out", pyb::arg("amend") = false,
           "amend=True: start from a copy of the existing run at target (to add or rewrite files).")
      .def_property_readonly("target", &OutputRun::target)
      .def_property_readonly("staging", &OutputRun::staging, "The folder to write the run's files into.")
      .def_property_readonly("committed", &OutputRun::committed)
      .def("path", &OutputRun::path, pyb::arg("name"),
           "Staging path of the run's file `name` (parent folders created).")
      .def("write", [](const OutputRun& r, const std::string& name, const pyb::bytes& b) { r.write(name, b); },
           pyb::arg("name"), pyb::arg("data"))
      .def("write", [](const OutputRun& r, const std::string& name, const std::string& s) { r.write(name, s); },
           pyb::arg("name"), pyb::arg("text"))
      .def("set_scenario", [](OutputRun& r, const std::filesystem::path& p) { r.set_scenario(p.string()); },
           pyb::arg("path"))
      .def("commit", &OutputRun::commit,
           "Write manifest.json and swap the run into place; returns the manifest's files (ManifestEntry).")
      .def("abort", &OutputRun::abort)
      .def("__enter__", [](OutputRun& r) -> OutputRun& { return r; }, pyb::return_value_policy::reference)
      .def("__exit__", [](OutputRun& r, const pyb::object&, const pyb::object&, const pyb::object&) {
        if (!r.committed()) r.abort();
        return false;
      });

  m.def("physical_memory_bytes", &caps::physical_memory_bytes,
        "This machine's physical memory (the smaller of RAM and a cgroup limit), bytes.");
  m.def("memory_budget", &caps::memory_budget, pyb::arg("requested_bytes"), pyb::arg("field") = "memory_cap",
        "The run's memory budget: refused (InputError) above the physical memory.");
  m.def("default_memory_budget", &caps::default_memory_budget);
  m.def("version", &freeswing_version);
  // A dict on purpose: a table of named constants to look up by name (docs/defaults.md), not a result.
  pyb::dict c;
  c["lock_angles"] = caps::kLockAngles;
  c["lock_samples"] = caps::kLockSamples;
  c["lock_seeds"] = caps::kLockSeeds;
  c["lock_sample_work"] = caps::kLockSampleWork;
  c["map_samples"] = caps::kMapSamples;
  c["grid_cells"] = caps::kGridCells;
  c["simulation_steps"] = caps::kSimulationSteps;
  c["trajectory_points"] = caps::kTrajectoryPoints;
  c["trajectory_samples"] = caps::kTrajectorySamples;
  c["planning_r"] = caps::kPlanningR;
  c["length_m"] = caps::kLength;
  c["mass"] = caps::kMass;
  c["urdf_bytes"] = caps::kUrdfBytes;
  c["urdf_depth"] = caps::kUrdfDepth;
  c["urdf_links"] = caps::kUrdfLinks;
  c["yaml_bytes"] = caps::kYamlBytes;
  c["read_seconds"] = caps::kReadSeconds;
  c["max_threads"] = caps::kMaxThreads;
  c["mesh_bytes"] = caps::kMeshBytes;
  m.attr("CAPS") = c;
}
