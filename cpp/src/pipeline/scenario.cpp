#include "freeswing/pipeline/scenario.hpp"

#include "freeswing/dynamics/active_joints.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/core/indices.hpp"
#include "freeswing/core/sampling.hpp"
#include "collision/obstacles_yaml.hpp"
#include "freeswing/planning/planner.hpp"
#include "freeswing/dynamics/controller.hpp"
#include "core/input_file.hpp"

namespace freeswing {

namespace {
namespace fs = std::filesystem;

struct Reader : detail::InputFields {
  void keys(const YAML::Node& m, const std::set<std::string>& allowed, const std::string& where) const {
    if (!m.IsMap()) fail(where.empty() ? "(top level)" : where, "expected a map");
    for (auto it = m.begin(); it != m.end(); ++it) {
      if (!it->first.IsScalar()) fail(where.empty() ? "(top level)" : where, "a key must be a plain name");
      const std::string k = it->first.Scalar();
      if (!allowed.count(k)) fail(join(where, k), "unknown field");
    }
  }
  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }
  double positive(const YAML::Node& v, const std::string& f) const {
    const double x = num(v, f);
    if (!(x > 0)) fail(f, "must be > 0");
    return x;
  }
  // An integer in [lo, cap] (caps.hpp), checked in floating point before any cast.
  std::int64_t count(const YAML::Node& v, const std::string& f, std::int64_t lo, double cap) const {
    const double x = num(v, f);
    if (x != std::floor(x) || x < lo) fail(f, "must be an integer >= " + std::to_string(lo));
    at_most(x, cap, f, "the value");
    return static_cast<std::int64_t>(x);
  }
  double at_most(double x, double cap, const std::string& f, const std::string& what) const {
    try {
      caps::check_count(x, cap, f, what);
    } catch (const InputError& e) {  // "<f>: <what> would be …" → "<file>: field '<f>': <what> would be …"
      std::string m = e.what();
      if (m.compare(0, f.size() + 2, f + ": ") == 0) m = m.substr(f.size() + 2);
      fail(f, m);
    }
    return x;
  }
  std::string str(const YAML::Node& v, const std::string& f) const {
    if (!v.IsScalar()) fail(f, "expected a string");
    return escape_invalid_utf8(v.Scalar());  // names reach JSON and Python strings
  }
  bool boolean(const YAML::Node& v, const std::string& f) const {
    try {
      if (v.IsScalar()) return v.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(f, "expected true or false");
  }
  std::vector<double> list(const YAML::Node& v, const std::string& f, size_t n = 0) const {
    if (!v.IsSequence()) fail(f, "expected a list of numbers");
    if (n && v.size() != n) fail(f, "expected " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
    std::vector<double> out;
    for (size_t i = 0; i < v.size(); ++i) out.push_back(num(v[i], f + "[" + std::to_string(i) + "]"));
    return out;
  }
  // One number (every joint) or a list of n (per joint).
  std::vector<double> scalar_or_list(const YAML::Node& v, const std::string& f, size_t n) const {
    if (v.IsScalar()) return {num(v, f)};
    if (!v.IsSequence()) fail(f, "expected a number (all joints) or a list of " + std::to_string(n) + " (per joint)");
    if (v.size() != n) fail(f, "expected " + std::to_string(n) + " values (J1..J" + std::to_string(n) + "), got " + std::to_string(v.size()));
    return list(v, f, n);
  }
  Eigen::Vector3d vec3(const YAML::Node& v, const std::string& f) const {
    auto l = list(v, f, 3);
    return {l[0], l[1], l[2]};
  }
};

std::string one_of(const Reader& R, const YAML::Node& v, const std::string& f,
                   const std::set<std::string>& allowed) {
  std::string s = R.str(v, f);
  if (!allowed.count(s)) {
    std::string all;
    for (auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
    R.fail(f, "'" + s + "' is not one of: " + all);
  }
  return s;
}

void known_planner(const Reader& R, const std::string& name, const std::string& f) {
  try {
    find_planner(name);
  } catch (const InputError& e) {
    std::string msg = e.what();
    const std::string pre = "planner: ";
    if (msg.compare(0, pre.size(), pre) == 0) msg = msg.substr(pre.size());
    R.fail(f, msg);
  }
}

Scenario read_scenario(const std::string& path, const std::string& data_dir);

// What a file is: a scenario (one failure), an atlas layer (a scenario without the state at
// failure, plus mission, joints and out) or a tasks file (tasks, planning and map only).
enum class Kind { Scenario, Atlas, Tasks };
const std::set<std::string> kScenarioKeys{"name", "description", "robot", "failed_joint", "q_at_failure_deg",
                                          "dq_at_failure_deg_s", "seed", "gravity", "limits", "lock_angle", "ik",
                                          "adjustment", "map", "planning", "trajectory", "obstacles", "collision"};
std::set<std::string> atlas_keys() {
  std::set<std::string> k = kScenarioKeys;
  for (const char* state : {"failed_joint", "q_at_failure_deg", "dq_at_failure_deg_s"}) k.erase(state);
  k.insert({"mission", "joints", "out"});
  return k;
}
void read_fields(const Reader& R, const YAML::Node& root, Scenario& s, Kind kind, AtlasFile* atlas,
                 const std::string& data_dir);

}  // namespace

Scenario load_scenario(const std::string& path, const std::string& data_dir) {
  try {
    return read_scenario(path, data_dir);
  } catch (const YAML::Exception& e) {  // a conversion the field checks did not foresee
    throw InputError(path + ": " + e.what());
  }
}

namespace {

Scenario read_scenario(const std::string& path, const std::string& data_dir) {
  Reader R{{path}};
  const YAML::Node root = detail::load_yaml_file(path, "scenario");
  Scenario s;
  s.path = path;
  R.keys(root, kScenarioKeys, "");
  for (const char* req : {"robot", "failed_joint", "q_at_failure_deg"})
    if (!root[req]) R.fail(req, "missing (required)");
  read_fields(R, root, s, Kind::Scenario, nullptr, data_dir);
  return s;
}

// Every field of one file into `s`: a field the file gives replaces the value before it (the
// defaults, or an earlier atlas layer's).
void read_fields(const Reader& R, const YAML::Node& root, Scenario& s, Kind kind, AtlasFile* atlas,
                 const std::string& data_dir) {
  const std::string& path = R.file;
  const bool one_failure = kind == Kind::Scenario;
  if (root["name"] && kind != Kind::Tasks) s.name = R.str(root["name"], "name");
  if (s.name.empty()) s.name = fs::path(path).stem().string();
  if (root["description"] && kind != Kind::Tasks) s.description = R.str(root["description"], "description");
  if (atlas) {
    auto file = [&](const char* key, std::string& out) {
      if (!root[key]) return;
      const std::string v = R.str(root[key], key);
      if (v.empty() || v.find('\0') != std::string::npos) R.fail(key, "expected a file name");
      out = (fs::path(path).parent_path() / v).lexically_normal().string();
    };
    file("mission", atlas->mission);
    file("out", atlas->out);
    if (const YAML::Node j = root["joints"]) {
      if (!j.IsSequence() || j.size() == 0) R.fail("joints", "expected a list of joints (J1 ... Jn or 1-based numbers)");
      atlas->joints.clear();
      for (size_t i = 0; i < j.size(); ++i) atlas->joints.push_back(R.str(j[i], "joints[" + std::to_string(i) + "]"));
    }
  }

  // robot: a path relative to the scenario file, or the name of a packaged robot; or a map
  // {file: <that>, base_link: …, tip_link: …} selecting the chain of a URDF tree.
  std::string rob, rob_field = "robot", srdf;
  if (!root["robot"]) {
    // an atlas layer that leaves the robot to another
  } else if (root["robot"].IsMap()) {
    const YAML::Node r = root["robot"];
    R.keys(r, {"file", "base_link", "tip_link", "srdf", "other_joints_deg"}, "robot");
    if (!r["file"]) R.fail("robot.file", "missing (required)");
    rob_field = "robot.file";
    rob = R.str(r["file"], rob_field);
    s.robot_chain = {};
    if (r["base_link"]) s.robot_chain.base_link = R.str(r["base_link"], "robot.base_link");
    if (r["tip_link"]) s.robot_chain.tip_link = R.str(r["tip_link"], "robot.tip_link");
    // The SRDF's <disable_collisions> (relative to the scenario), and the off-chain joints'
    // positions (deg; m for a prismatic joint): docs/collision.md.
    if (r["srdf"]) {
      srdf = (fs::path(path).parent_path() / R.str(r["srdf"], "robot.srdf")).lexically_normal().string();
      std::error_code ec;
      if (!fs::is_regular_file(srdf, ec)) R.fail("robot.srdf", "no file '" + srdf + "'");
    }
    if (const YAML::Node o = r["other_joints_deg"]) {
      if (!o.IsMap()) R.fail("robot.other_joints_deg", "expected a map {joint name: value}");
      for (const auto& kv : o) {
        const std::string name = kv.first.Scalar();
        s.robot_chain.other_joints_deg[name] = R.num(kv.second, "robot.other_joints_deg." + name);
      }
    }
  } else {
    rob = R.str(root["robot"], "robot");
    s.robot_chain = {};
  }
  auto exists = [](const fs::path& p) {
    std::error_code ec;  // a name the file system refuses (too long, ...) is simply not there
    return fs::exists(p, ec);
  };
  if (!root["robot"]) {
  } else if (rob.empty() || rob.find('\0') != std::string::npos) {
    R.fail(rob_field, "expected a file or robot name");
  } else if (atlas && !atlas->robot_file.empty()) {
    s.robot_path = atlas->robot_file;  // a worker's copy of the robot: the layers give its chain only
  } else if (fs::path cand = fs::path(path).parent_path() / rob; exists(cand)) {
    s.robot_path = cand.lexically_normal().string();
  } else if (exists(rob)) {
    s.robot_path = rob;
  } else if (!data_dir.empty() && exists(fs::path(data_dir) / "robots" / (rob + ".yaml"))) {
    s.robot_path = (fs::path(data_dir) / "robots" / (rob + ".yaml")).string();
  } else {
    R.fail(rob_field, "no robot file '" + rob + "' (relative to the " + (one_failure ? "scenario" : "atlas file") +
                          ", or a packaged robot name)");
  }
  std::vector<double> q;
  if (one_failure) {
    s.failed_joint = R.str(root["failed_joint"], "failed_joint");
    q = R.list(root["q_at_failure_deg"], "q_at_failure_deg");
    s.q_at_failure = Eigen::Map<Eigen::VectorXd>(q.data(), q.size()) * kRadPerDeg;
    s.dq_at_failure = Eigen::VectorXd::Zero(q.size());
    if (root["dq_at_failure_deg_s"]) {
      auto dq = R.list(root["dq_at_failure_deg_s"], "dq_at_failure_deg_s", q.size());
      s.dq_at_failure = Eigen::Map<Eigen::VectorXd>(dq.data(), dq.size()) * kRadPerDeg;
    }
  } else if (root["limits"]) {  // per-joint limits: as many as the robot has joints
    if (s.robot_path.empty()) R.fail("limits", "give the robot first (its joints number the limits)");
    q.resize(Robot::from_file(s.robot_path, s.robot_chain).n());
  }
  if (root["seed"]) s.seed = static_cast<std::uint64_t>(R.count(root["seed"], "seed", 0, 1e15));
  if (root["gravity"]) s.gravity = R.vec3(root["gravity"], "gravity");
  if (const YAML::Node n = root["limits"]) {
    R.keys(n, {"max_velocity_deg_s", "max_acceleration_deg_s2", "brake_torque_nm"}, "limits");
    auto rad = [&](const char* key, std::vector<double>& out) {
      if (!n[key]) return;
      const std::string f = std::string("limits.") + key;
      out = R.scalar_or_list(n[key], f, q.size());
      for (double& x : out) {
        if (!(x > 0)) R.fail(f, "must be > 0");
        x *= kRadPerDeg;
      }
    };
    rad("max_velocity_deg_s", s.limits.max_velocity);
    rad("max_acceleration_deg_s2", s.limits.max_acceleration);
    // The brakes' holding torques (N m): one value for every joint, or one per joint (0: none
    // for that joint); where the robot file gives one, only a lower value counts.
    if (n["brake_torque_nm"]) {
      s.limits.brake_torque = R.scalar_or_list(n["brake_torque_nm"], "limits.brake_torque_nm", q.size());
      const bool one = s.limits.brake_torque.size() == 1;
      for (double x : s.limits.brake_torque)
        if (one ? !(x > 0) : !(x >= 0)) R.fail("limits.brake_torque_nm", one ? "must be > 0 (N m)" : "must be >= 0 (N m; 0: no brake torque for that joint)");
    }
  }

  // The robot, checked against the scenario now rather than stages later (an atlas: per row);
  // a refusal that does not name the scenario (a robot path outside its folder, /dev/zero) is
  // given its field.
  if (one_failure) {
  const Robot robot = [&] {
    try {
      return Robot::from_file(s.robot_path, s.robot_chain);
    } catch (const InputError& e) {
      const std::string m = e.what();
      if (m.find(path) != std::string::npos) throw;
      throw InputError(path + ": field 'robot': " + m);
    }
  }();
  const int k = robot.joint_index(s.failed_joint, path + ": field 'failed_joint'");
  if (s.q_at_failure.size() != robot.n())
    R.fail("q_at_failure_deg", "expected " + std::to_string(robot.n()) + " angles for robot '" +
                                   robot.name() + "', got " + std::to_string(s.q_at_failure.size()));
  for (int i = 0; i < robot.n(); ++i) {
    const Joint& J = robot.joints()[i];
    if (!within_limits(J, s.q_at_failure(i))) {
      std::ostringstream m;
      m << J.name << (J.label.empty() ? "" : " (" + J.label + ")") << " = " << s.q_at_failure(i) / kRadPerDeg
        << " deg is outside its limits [" << J.lower / kRadPerDeg << ", " << J.upper / kRadPerDeg << "] deg";
      R.fail("q_at_failure_deg", m.str());
    }
  }
  const std::string why = redundancy_refusal(robot, k);
  if (!why.empty()) R.fail("failed_joint", why);
  }

  if (const YAML::Node n = root["lock_angle"]) {
    R.keys(n, {"step_deg", "range_deg", "thresholds", "samples", "seeds", "cell", "characteristic_length",
               "converge", "choose"}, "lock_angle");
    auto& L = s.lock_angle;
    if (n["step_deg"]) L.step = R.positive(n["step_deg"], "lock_angle.step_deg") * kRadPerDeg;
    if (n["range_deg"]) {
      auto r = R.list(n["range_deg"], "lock_angle.range_deg", 2);
      if (!(r[0] < r[1])) R.fail("lock_angle.range_deg", "lower must be below upper");
      L.range = std::make_pair(r[0] * kRadPerDeg, r[1] * kRadPerDeg);
    }
    const double span = L.range ? L.range->second - L.range->first : 2 * M_PI;
    R.at_most(span / L.step + 1, caps::kLockAngles, "lock_angle.step_deg", "the swept angles");
    if (const YAML::Node t = n["thresholds"]) {
      const std::string w = "lock_angle.thresholds";
      R.keys(t, {"manipulability", "condition_number", "min_singular_value", "top_fraction", "margin"}, w);
      const bool abs = t["manipulability"] || t["condition_number"] || t["min_singular_value"];
      if (int(abs) + int(bool(t["top_fraction"])) + int(bool(t["margin"])) > 1)
        R.fail(w, "give one of margin or top_fraction (rules for any arm) or absolute values "
                  "(manipulability, condition_number, min_singular_value)");
      if (t["top_fraction"]) {
        L.top_fraction = R.num(t["top_fraction"], w + ".top_fraction");
        if (!(L.top_fraction > 0 && L.top_fraction <= 1)) R.fail(w + ".top_fraction", "must be in (0, 1]");
        L.threshold_rule = ThresholdRule::TopFraction;
      }
      if (t["margin"]) {
        L.margin = R.num(t["margin"], w + ".margin");
        if (!(L.margin >= 0 && L.margin < 1)) R.fail(w + ".margin", "must be in [0, 1)");
        L.threshold_rule = ThresholdRule::Relative;
      }
      if (abs) L.threshold_rule = ThresholdRule::Absolute;
      if (abs) {
        // Absolute values: a missing one is the paper's.
        L.absolute_thresholds = true;
        if (t["manipulability"]) L.w_min = R.num(t["manipulability"], w + ".manipulability");
        if (t["condition_number"]) L.kappa_max = R.num(t["condition_number"], w + ".condition_number");
        if (t["min_singular_value"]) L.s_min = R.num(t["min_singular_value"], w + ".min_singular_value");
        if (L.kappa_max < 1) R.fail(w + ".condition_number", "must be >= 1");
      }
    }
    if (n["samples"]) L.samples = R.count(n["samples"], "lock_angle.samples", 1, caps::kLockSamples);
    if (n["seeds"]) L.seeds = static_cast<int>(R.count(n["seeds"], "lock_angle.seeds", 1, caps::kLockSeeds));
    R.at_most(double(L.samples) * L.seeds, caps::kLockSampleWork, "lock_angle.samples",
              "samples x seeds");
    if (n["cell"]) L.cell = R.positive(n["cell"], "lock_angle.cell");
    if (n["characteristic_length"]) {
      L.characteristic_length = R.num(n["characteristic_length"], "lock_angle.characteristic_length");
      if (L.characteristic_length < 0) R.fail("lock_angle.characteristic_length", "must be >= 0 (0 = no scaling)");
    }
    if (n["choose"]) L.choose = one_of(R, n["choose"], "lock_angle.choose", {"nearest", "ikpi"});
    if (n["converge"]) L.converge = R.boolean(n["converge"], "lock_angle.converge");
  }
  if (const YAML::Node n = root["ik"]) {
    R.keys(n, {"multistart_seeds", "sweep_samples"}, "ik");
    if (n["multistart_seeds"]) s.ik.multistart_seeds = static_cast<int>(R.count(n["multistart_seeds"], "ik.multistart_seeds", 1, 1e5));
    if (n["sweep_samples"]) s.ik.sweep_samples = static_cast<int>(R.count(n["sweep_samples"], "ik.sweep_samples", 8, 1e5));
  }
  if (const YAML::Node n = root["adjustment"]) {
    if (n["gravity"])
      R.fail("adjustment.gravity", "replaced by the top-level field 'gravity: [gx, gy, gz]' (m/s^2, base frame)");
    R.keys(n, {"controller", "omega_n", "zeta", "friction", "dt", "t_max", "max_ee_excursion_m", "params", "active",
               "brake", "rechoices"}, "adjustment");
    auto& A = s.adjustment;
    if (n["controller"]) A.controller = R.str(n["controller"], "adjustment.controller");
    // Through the registry: a controller registered at run time is known here too.
    try {
      const ControllerSpec& spec = find_controller(A.controller).spec;
      if (const YAML::Node p = n["params"]) {
        if (!p.IsMap()) R.fail("adjustment.params", "expected a map {name: value} of the controller's parameters");
        A.params.clear();
        for (auto it = p.begin(); it != p.end(); ++it) {
          if (!it->first.IsScalar()) R.fail("adjustment.params", "a key must be a plain name");
          A.params[it->first.Scalar()] = R.num(it->second, "adjustment.params." + it->first.Scalar());
        }
      }
      controller_params(spec, A.params, "adjustment.params");
    } catch (const InputError& e) {  // "controller: …" / "adjustment.params.x: …" → "<file>: field '…': …"
      std::string m = e.what();
      if (m.rfind(R.file + ": ", 0) == 0) throw;
      if (m.rfind("controller: ", 0) == 0) R.fail("adjustment.controller", m.substr(12));
      const size_t colon = m.find(": ");
      R.fail(m.substr(0, colon), m.substr(colon + 2));
    }
    if (const YAML::Node a = n["active"]) {
      std::string t;
      if (a.IsSequence()) {
        for (std::size_t i = 0; i < a.size(); ++i) t += (i ? ", " : "[") + R.str(a[i], "adjustment.active");
        t += "]";
      } else {
        t = R.str(a, "adjustment.active");
      }
      try {
        parse_active_spec(t, "value");
      } catch (const InputError& e) {
        R.fail("adjustment.active", e.what());
      }
      A.active = t;
    }
    if (n["brake"]) A.brake = one_of(R, n["brake"], "adjustment.brake", {"auto", "settled", "in-motion"});
    if (n["rechoices"]) A.rechoices = static_cast<int>(R.count(n["rechoices"], "adjustment.rechoices", 0, 1000));
    if (n["omega_n"]) A.omega_n = R.positive(n["omega_n"], "adjustment.omega_n");
    if (n["zeta"]) A.zeta = R.positive(n["zeta"], "adjustment.zeta");
    if (n["friction"]) {
      A.friction = R.num(n["friction"], "adjustment.friction");
      if (*A.friction < 0) R.fail("adjustment.friction", "must be >= 0");
    }
    if (n["dt"]) A.dt = R.positive(n["dt"], "adjustment.dt");
    if (A.dt > 0.1) R.fail("adjustment.dt", "must be in (0, 0.1] s");
    if (n["t_max"]) A.t_max = R.positive(n["t_max"], "adjustment.t_max");
    if (n["max_ee_excursion_m"]) A.max_ee_excursion_m = R.positive(n["max_ee_excursion_m"], "adjustment.max_ee_excursion_m");
    if (A.t_max > 1e5) R.fail("adjustment.t_max", "must be in (0, 1e5] s");
    R.at_most(A.t_max / A.dt, caps::kSimulationSteps, "adjustment.dt", "the simulation steps t_max / dt");
  }
  if (const YAML::Node n = root["map"]) {
    R.keys(n, {"mode", "cell", "box", "samples", "kappa_scale", "branch"}, "map");
    auto& M = s.map;
    if (n["mode"]) M.mode = one_of(R, n["mode"], "map.mode", {"fixed-attitude", "fixed-attitude-branch", "monte-carlo"});
    if (n["cell"]) M.cell = R.positive(n["cell"], "map.cell");
    if (n["box"]) {
      auto b = R.list(n["box"], "map.box", 6);
      for (int a = 0; a < 3; ++a)
        if (!(b[a] < b[a + 3])) R.fail("map.box", "each max must exceed its min (xmin ymin zmin xmax ymax zmax)");
      M.box = Eigen::Map<Eigen::Matrix<double, 6, 1>>(b.data());
    }
    if (M.box && M.cell > 0) {  // cell 0: the arm's, checked with the robot (treatment.cpp)
      double cells = 1;
      for (int a = 0; a < 3; ++a) cells *= std::ceil(((*M.box)(a + 3) - (*M.box)(a)) / M.cell);
      R.at_most(cells, caps::kGridCells, "map.cell", "the cells of map.box");
    }
    if (n["samples"]) M.samples = R.count(n["samples"], "map.samples", 1, caps::kMapSamples);
    if (n["kappa_scale"]) M.kappa_scale = one_of(R, n["kappa_scale"], "map.kappa_scale", {"log", "linear"});
    if (const YAML::Node b = n["branch"]) {
      const std::string w = "map.branch";
      R.keys(b, {"max_step_deg", "start_step", "start_attitude_step_deg", "start_joint_step_deg"}, w);
      if (b["max_step_deg"]) M.branch_max_step = R.positive(b["max_step_deg"], w + ".max_step_deg") * kRadPerDeg;
      if (b["start_step"]) M.branch_start_step = R.positive(b["start_step"], w + ".start_step");
      if (b["start_attitude_step_deg"])
        M.branch_start_attitude_step = R.positive(b["start_attitude_step_deg"], w + ".start_attitude_step_deg") * kRadPerDeg;
      if (b["start_joint_step_deg"])
        M.branch_start_joint_step = R.positive(b["start_joint_step_deg"], w + ".start_joint_step_deg") * kRadPerDeg;
    }
  }
  auto read_tasks = [&](const YAML::Node& t, const std::string& where) {
    if (!t.IsSequence() || t.size() == 0) R.fail(where, "expected a non-empty list of tasks");
    std::vector<ScenarioTask> tasks;
    std::set<std::string> names;
    for (size_t i = 0; i < t.size(); ++i) {
      const std::string w = where + "[" + std::to_string(i) + "]";
      R.keys(t[i], {"name", "start", "goal"}, w);
      ScenarioTask task;
      task.name = t[i]["name"] ? R.str(t[i]["name"], w + ".name") : "task" + std::to_string(i + 1);
      if (!one_failure) {  // an atlas names its table's columns after the tasks
        for (char c : task.name)
          if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
            R.fail(w + ".name", "'" + task.name + "': use letters, digits, '_' or '-' (it names columns)");
        if (!names.insert(task.name).second) R.fail(w + ".name", "'" + task.name + "' is used twice");
      }
      if (!t[i]["goal"]) R.fail(w + ".goal", "missing (required)");
      task.goal = R.vec3(t[i]["goal"], w + ".goal");
      if (t[i]["start"]) task.start = R.vec3(t[i]["start"], w + ".start");
      tasks.push_back(task);
    }
    s.planning.tasks = std::move(tasks);
  };
  if (const YAML::Node n = root["planning"]) {
    R.keys(n, {"planner", "compare_with", "r", "u_min", "reduce", "corner_cutting", "tasks"}, "planning");
    auto& P = s.planning;
    if (n["planner"]) P.planner = R.str(n["planner"], "planning.planner");
    known_planner(R, P.planner, "planning.planner");
    if (n["compare_with"]) {
      if (!n["compare_with"].IsSequence()) R.fail("planning.compare_with", "expected a list of planner names");
      P.compare_with.clear();
      for (size_t i = 0; i < n["compare_with"].size(); ++i) {
        const std::string f = "planning.compare_with[" + std::to_string(i) + "]";
        P.compare_with.push_back(R.str(n["compare_with"][i], f));
        known_planner(R, P.compare_with.back(), f);
      }
    }
    if (n["r"]) {
      P.r = R.num(n["r"], "planning.r");
      if (P.r < 0) R.fail("planning.r", "must be >= 0");
      R.at_most(P.r, caps::kPlanningR, "planning.r", "r");
    }
    if (n["u_min"]) {
      P.u_min = R.num(n["u_min"], "planning.u_min");
      if (P.u_min < 0 || P.u_min > 3) R.fail("planning.u_min", "must be in [0, 3]");
    }
    if (n["reduce"]) P.reduce = R.boolean(n["reduce"], "planning.reduce");
    if (n["corner_cutting"]) P.corner_cutting = R.boolean(n["corner_cutting"], "planning.corner_cutting");
    if (n["tasks"]) read_tasks(n["tasks"], "planning.tasks");
  }
  if (kind == Kind::Tasks) {
    if (root["tasks"] && root["planning"] && root["planning"]["tasks"])
      R.fail("tasks", "give the tasks once (top-level 'tasks' or 'planning.tasks')");
    if (root["tasks"]) read_tasks(root["tasks"], "tasks");
    if (!root["tasks"] && !(root["planning"] && root["planning"]["tasks"])) R.fail("tasks", "the file gives no tasks");
  }
  if (root["obstacles"] || one_failure) s.obstacles = parse_obstacles(root["obstacles"], path);
  const std::string srdf_before = s.collision.srdf;  // an atlas layer without the robot keeps its SRDF
  if (root["collision"] || one_failure) s.collision = parse_collision_settings(root["collision"], path);
  s.collision.srdf = root["robot"] ? srdf : srdf_before;
  if (one_failure && s.planning.tasks.empty()) R.fail("planning.tasks", "missing: at least one task with a goal");
  if (const YAML::Node n = root["trajectory"]) {
    R.keys(n, {"ds", "dt", "path_tolerance", "corners"}, "trajectory");
    if (n["corners"]) {
      const std::string c = R.str(n["corners"], "trajectory.corners");
      if (c != "stop" && c != "blend") R.fail("trajectory.corners", "must be stop or blend, not '" + c + "'");
      s.trajectory.corners = c == "blend" ? Corners::blend : Corners::stop;
    }
    // Smallest steps (caps: 1e6 dense points or samples would then cover only 1 m or 1 s).
    if (n["ds"]) s.trajectory.ds = R.positive(n["ds"], "trajectory.ds");
    if (s.trajectory.ds < 1e-6) R.fail("trajectory.ds", "must be >= 1e-6 m");
    if (n["dt"]) s.trajectory.dt = R.positive(n["dt"], "trajectory.dt");
    if (s.trajectory.dt < 1e-6) R.fail("trajectory.dt", "must be >= 1e-6 s");
    if (n["path_tolerance"]) s.trajectory.path_tolerance = R.positive(n["path_tolerance"], "trajectory.path_tolerance");
  }
}

}  // namespace

AtlasFile load_atlas(const std::vector<AtlasLayer>& layers, const std::string& data_dir,
                     const std::string& robot_file) {
  AtlasFile a;
  a.robot_file = robot_file;
  if (!robot_file.empty()) a.scenario.robot_path = robot_file;
  for (const AtlasLayer& L : layers) {
    Reader R{{L.path}};
    YAML::Node root;
    if (double(L.text.size()) > caps::kYamlBytes)
      throw InputError(L.path + ": " + std::to_string(L.text.size()) + " bytes, above the cap of " +
                       std::to_string(static_cast<long long>(caps::kYamlBytes)) + " bytes");
    try {
      root = L.text.empty() ? detail::load_yaml_file(L.path, "atlas") : YAML::Load(L.text);
    } catch (const YAML::Exception& e) {
      throw InputError(L.path + ": not valid YAML: " + e.what());
    }
    if (root.IsNull()) continue;  // an empty file
    if (L.kind == AtlasLayerKind::Tasks)
      R.keys(root, {"name", "description", "tasks", "planning", "map"}, "");
    else
      R.keys(root, atlas_keys(), "");
    if (a.scenario.path.empty()) a.scenario.path = L.path;
    try {
      read_fields(R, root, a.scenario, L.kind == AtlasLayerKind::Tasks ? Kind::Tasks : Kind::Atlas, &a, data_dir);
    } catch (const YAML::Exception& e) {
      throw InputError(L.path + ": " + e.what());
    }
  }
  return a;
}

Scenario atlas_state_scenario(const AtlasFile& atlas, const std::string& failed_joint, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& dq, std::uint64_t seed) {
  Scenario s = atlas.scenario;
  const std::string& path = s.path;
  if (s.robot_path.empty()) throw InputError(path + ": field 'robot': missing (required)");
  const Robot robot = Robot::from_file(s.robot_path, s.robot_chain);
  const int k = robot.joint_index(failed_joint, path + ": joint");
  if (q.size() != robot.n() || dq.size() != robot.n())
    throw InputError(path + ": the state has " + std::to_string(q.size()) + " angles and " + std::to_string(dq.size()) +
                     " rates, robot '" + robot.name() + "' " + std::to_string(robot.n()) + " joints");
  s.failed_joint = robot.joints()[k].name;
  s.q_at_failure = q, s.dq_at_failure = dq, s.seed = seed;
  const std::string why = redundancy_refusal(robot, k);
  if (!why.empty()) throw InputError(path + ": joint " + s.failed_joint + ": " + why);
  return s;
}

std::string redundancy_refusal(const Robot& robot, int failed) {
  const std::string who = "robot '" + robot.name() + "' with " + robot.joints()[failed].name + " locked";
  const int free = robot.n() - 1;
  if (free != 6)
    return who + " keeps " + std::to_string(free) + " joint" + (free == 1 ? "" : "s") +
           (free < 6 ? ", fewer than the 6 an end-effector pose needs: the arm is not redundant, so a "
                       "free-swinging joint cannot be locked and the task pose kept"
                     : "; the treatment needs exactly 6 (a 7-joint arm): the locked-arm inverse "
                       "kinematics solves 6-joint chains");
  // Rank: the six remaining columns must span all six directions somewhere (deterministic
  // configurations over the whole joint space, the failed joint included).
  const std::vector<double> zero(robot.n(), 0.0);
  std::vector<double> q(robot.n());
  double best = 0;
  for (int k = 0; k < 64; ++k) {
    sample_configuration(robot, 0, zero.data(), 0x5EDu, k, q.data());
    const DegradedIndices d = degraded_indices(robot, q.data(), JointMask(1u) << failed);
    if (std::isfinite(d.condition_number)) best = std::max(best, 1.0 / d.condition_number);
  }
  if (!(best > 1e-9))
    return who + ": the 6 remaining joints cannot move the end-effector in all 6 directions (their "
                 "Jacobian has rank < 6 everywhere: two of them share an axis, or the chain is planar)";
  return "";
}

}  // namespace freeswing
