// Path planning on DWWIKP maps: the planner registry, plan(), path measures, point reduction and
// the voxel traversal (exposed for tests and plots).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "freeswing/planning/plan_json.hpp"
#include "freeswing/planning/planner.hpp"
#include "freeswing/planning/voxel_traversal.hpp"
#include "bindings.hpp"
#include "typed.hpp"
#include "py_collision_world.hpp"
#include "freeswing/core/caps.hpp"

using namespace freeswing;
using namespace freeswing::py;

namespace {

using FArray = pyb::array_t<float, pyb::array::c_style | pyb::array::forcecast>;

// The map view: the array must have the grid's shape (kept alive by the caller's reference).
PlanMap map_view(const GridSpec& g, const FArray& u, const std::string& arg) {
  g.validate("grid");
  require(u.ndim() == 3 && u.shape(0) == g.shape[0] && u.shape(1) == g.shape[1] && u.shape(2) == g.shape[2],
          arg + ": expected an array of the grid's shape (" + std::to_string(g.shape[0]) + ", " +
              std::to_string(g.shape[1]) + ", " + std::to_string(g.shape[2]) + ")");
  return PlanMap{g, u.data()};
}

std::vector<Eigen::Vector3d> as_points(const pyb::handle& obj, const std::string& arg) {
  DArray a = as_darray(obj, arg);
  require(a.ndim() == 2 && a.shape(1) == 3, arg + ": expected an array of shape (k, 3) (m)");
  std::vector<Eigen::Vector3d> p(a.shape(0));
  for (pyb::ssize_t k = 0; k < a.shape(0); ++k) p[k] = Eigen::Vector3d(a.at(k, 0), a.at(k, 1), a.at(k, 2));
  return p;
}

// The measures a planner's path and a measured polyline share, bound once for both (the same
// names and meaning: measure_path's, docs/planning.md).
template <class Cls>
void measure_fields(Cls& c) {
  using T = typename Cls::type;
  c.def_readonly("length_m", &T::length_m, "m")
      .def_readonly("cost", &T::cost, "integral of (1 + r/U) ds along the path (comparable)")
      .def_readonly("min_ikpi", &T::min_ikpi, "over the cells it crosses (reachable ones)")
      .def_readonly("mean_ikpi", &T::mean_ikpi, "over the cells it crosses (reachable ones)")
      .def_readonly("cells_passed", &T::cells_passed)
      .def_readonly("cells_below_u_min", &T::cells_below_u_min)
      .def_readonly("cells_unreachable", &T::cells_unreachable);
}

DArray points_array(const std::vector<Eigen::Vector3d>& p) {
  DArray a = new_array({static_cast<pyb::ssize_t>(p.size()), 3});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t k = 0; k < p.size(); ++k)
    for (int j = 0; j < 3; ++j) w(k, j) = p[k](j);
  return a;
}

Eigen::Vector3d as_point(const pyb::handle& obj, const std::string& arg) {
  DArray a = as_darray(obj, arg);
  require(a.ndim() == 1 && a.shape(0) == 3, arg + ": expected 3 coordinates x y z (m)");
  return {a.at(0), a.at(1), a.at(2)};
}

// measure_path's answer: the measures and the per-cell profile.
struct MeasuredPath : PathMeasures {
  PathProfile profile;
};

}  // namespace

void bind_planning(pybind11::module_& m) {
  auto param = pyb::class_<PlannerParam>(m, "PlannerParam", "One parameter of a planner's own (OMPL ParamSet style).");
  readonly(param, FS_FIELD(PlannerParam, name),
                  FS_FIELD(PlannerParam, default_value),
                  FS_FIELD(PlannerParam, range, "OMPL's range suggestion ('lo:step:hi', 'a,b' or '')"));
  typed(param, {"name", "default_value", "range"});

  auto spec = pyb::class_<PlannerSpec>(m, "PlannerSpec", "What a registered planner does and the parameters it takes.");
  readonly(spec, FS_FIELD(PlannerSpec, name),
                 FS_FIELD(PlannerSpec, description),
                 FS_FIELD(PlannerSpec, honours_u_min, "cells below u_min are impassable; a start or goal below it is refused"),
                 FS_FIELD(PlannerSpec, uses_time_limit, "an anytime sampler: it runs for the whole time_limit"),
                 FS_FIELD(PlannerSpec, proves_infeasibility, "found=False means that no path exists, not that none was found in time"),
                 FS_FIELD(PlannerSpec, joint_space, "plans in the locked arm's joint space: plan() needs arm=; no point reduction"),
                 FS_FIELD(PlannerSpec, params));
  typed(spec, {"name", "honours_u_min", "uses_time_limit", "proves_infeasibility", "joint_space", "params"});
  with_json<PlannerSpec>(spec);

  m.attr("DEFAULT_PLANNER") = kDefaultPlanner;
  m.def("planner_specs", [] {
    std::vector<PlannerSpec> v;
    for (const auto& p : planner_registry()) v.push_back(p.spec);
    return v;
  }, "The registered planners' specs, in registry order.");
  m.def("planner_spec", [](const std::string& name) { return find_planner(name).spec; }, pyb::arg("name"),
        "The spec of one planner (InputError naming the known ones if it is not registered).");

  auto req = pyb::class_<PlanRequest>(m, "PlanRequest", "Options of a planning run (start, goal and the planner settings).")
      .def_readwrite("start", &PlanRequest::start, "m, map frame")
      .def_readwrite("goal", &PlanRequest::goal, "m, map frame")
      .def_readwrite("r", &PlanRequest::r, "cost coefficient of the IKPI term r / U (paper: 5)")
      .def_readwrite("u_min", &PlanRequest::u_min, "minimum admissible IKPI (paper: 1.2)")
      .def_readwrite("reduce", &PlanRequest::reduce, "apply point reduction to the found path")
      .def_readwrite("corner_cutting", &PlanRequest::corner_cutting,
                     "False (default): a diagonal move or reduced segment may pass a face, edge or corner only "
                     "if every cell sharing it is passable, and the measures count every touched cell; True: "
                     "the paper's corner cutting")
      .def_readwrite("seed", &PlanRequest::seed, "seed of the sampling-based planners")
      .def_readwrite("time_limit", &PlanRequest::time_limit, "s: planning time of the anytime samplers")
      .def_readwrite("memory_cap", &PlanRequest::memory_cap, "bytes of search state a grid planner may allocate")
      .def_readwrite("params", &PlanRequest::params, "the planner's own parameters by name, as text");
  typed_options<PlanRequest>(req, {"start", "goal", "r", "u_min", "reduce", "seed", "time_limit", "params"});
  with_json<PlanRequest>(req);

  auto res = pyb::class_<PlanResult>(m, "PlanResult", "A planning result, measured the same way for every planner.");
  readonly(res, FS_FIELD(PlanResult, planner),
                FS_FIELD(PlanResult, infeasible, "why the start or goal cannot be used on this map (no search ran); empty otherwise"),
                FS_FIELD(PlanResult, found),
                FS_FIELD(PlanResult, status));
  res.def_property_readonly("waypoints", [](const PlanResult& r) { return points_array(r.waypoints); },
                    "(k, 3) m: start … goal (after reduction when requested); empty when not found");
  readonly(res, FS_FIELD(PlanResult, raw_waypoints, "waypoints before reduction"),
                FS_FIELD(PlanResult, search_cost, "the planner's own objective (before reduction)"),
                FS_FIELD(PlanResult, expansions),
                FS_FIELD(PlanResult, state_bytes_per_cell),
                FS_FIELD(PlanResult, time_s),
                FS_FIELD(PlanResult, reduce_time_s),
                FS_FIELD(PlanResult, last_check_s));
  res.def_property_readonly("joint_path", [](const PlanResult& r) -> pyb::object {
            if (r.joint_path.empty()) return pyb::none();
            DArray jp = new_array({static_cast<pyb::ssize_t>(r.joint_path.size()), static_cast<pyb::ssize_t>(r.joint_path[0].size())});
            for (size_t k = 0; k < r.joint_path.size(); ++k)
              for (int i = 0; i < r.joint_path[k].size(); ++i) jp.mutable_at(k, i) = r.joint_path[k](i);
            return std::move(jp); },
            "joint-space planners: (k, n) rad, start … goal (waypoints is the end-effector through them); else None");
  measure_fields(res);
  readonly_view(res, "request", &PlanResult::request, "the request it answers (read-only)");
  typed(res, {"planner", "found", "status", "waypoints", "length_m", "cost", "min_ikpi", "cells_below_u_min"});
  with_json<PlanResult>(res);

  auto meas = pyb::class_<MeasuredPath>(m, "PathMeasures", "Measures of a polyline on a map, with its per-cell profile.");
  measure_fields(meas);
  meas.def_readonly("inside", &MeasuredPath::inside, "False if a waypoint lies outside the map")
      .def_property_readonly("cells", [](const MeasuredPath& p) {
            pyb::array_t<std::int64_t> c(static_cast<pyb::ssize_t>(p.profile.cells.size()));
            std::copy(p.profile.cells.begin(), p.profile.cells.end(), c.mutable_data());
            return c; }, "flat indices of the crossed cells, consecutive repeats merged")
      .def_property_readonly("s0", [](const MeasuredPath& p) { return pyb::array_t<double>(p.profile.s0.size(), p.profile.s0.data()); },
                             "arc length at entry of each cell (m)")
      .def_property_readonly("s1", [](const MeasuredPath& p) { return pyb::array_t<double>(p.profile.s1.size(), p.profile.s1.data()); },
                             "arc length at exit of each cell (m)")
      .def_property_readonly("u", [](const MeasuredPath& p) { return pyb::array_t<float>(p.profile.u.size(), p.profile.u.data()); },
                             "U of each crossed cell (NaN = unreachable)");
  typed(meas, {"length_m", "cost", "min_ikpi", "mean_ikpi", "cells_passed", "cells_below_u_min", "cells_unreachable"});

  m.def(
      "plan",
      [](const std::string& planner, const GridSpec& g, const FArray& u, const pyb::handle& start,
         const pyb::handle& goal, const pyb::object& options, const pyb::object& arm, const pyb::kwargs& kw) {
        const PlanMap map = map_view(g, u, "ikpi");
        PlanRequest q = options_from<PlanRequest>(options, kw, "plan");
        q.start = as_point(start, "start");
        q.goal = as_point(goal, "goal");
        q.memory_cap = caps::memory_budget(q.memory_cap, "memory_cap");
        // Joint-space planners: arm = (robot, failed_joint, q_start, attitude, CollisionWorld|None),
        // an argument (not an option): its objects must outlive the call.
        JointSpaceContext ctx;
        std::shared_ptr<Robot> robot;
        if (!arm.is_none()) {
          auto t = pyb::cast<pyb::tuple>(arm);
          require(t.size() == 5, "arm: expected (robot, failed_joint, q_start, attitude, collision)");
          robot = std::make_shared<Robot>(pyb::cast<const Robot&>(t[0]));
          ctx.robot = robot.get();
          ctx.locked = one_joint(*robot, t[1]);
          ctx.q_start = pyb::cast<Eigen::VectorXd>(t[2]);
          robot->check_q(ctx.q_start, "q_start");
          ctx.attitude = pyb::cast<Eigen::Matrix3d>(t[3]);
          if (!t[4].is_none()) ctx.collision = pyb::cast<const PyWorld&>(t[4]).world.get();
          q.joint = &ctx;
        }
        PlanResult res;
        {
          pyb::gil_scoped_release nogil;
          res = plan(planner, map, q);
        }
        res.request.joint = nullptr;  // the context lives on this call's stack only
        return res;
      },
      pyb::arg("planner"), pyb::arg("grid"), pyb::arg("ikpi"), pyb::arg("start"), pyb::arg("goal"),
      pyb::arg("options") = pyb::none(), pyb::arg("arm") = pyb::none(),
      "Plan from start to goal on the map (grid, ikpi). options: a PlanRequest (its start and goal are "
      "replaced); keywords override its fields. The joint-space planners (PlannerSpec.joint_space) "
      "need arm = (robot, failed_joint, q_start, attitude, CollisionWorld or None). Returns a "
      "PlanResult (see docs/planning.md).");

  m.def(
      "measure_path",
      [](const GridSpec& g, const FArray& u, const pyb::handle& waypoints, double r, double u_min,
         bool corner_cutting) {
        const PlanMap map = map_view(g, u, "ikpi");
        const auto path = as_points(waypoints, "waypoints");
        MeasuredPath out;
        static_cast<PathMeasures&>(out) =
            measure_path(map, path, r, u_min, &out.profile, traversal_for(corner_cutting));
        return out;
      },
      pyb::arg("grid"), pyb::arg("ikpi"), pyb::arg("waypoints"), pyb::arg("r") = PlanRequest{}.r,
      pyb::arg("u_min") = PlanRequest{}.u_min, pyb::arg("corner_cutting") = PlanRequest{}.corner_cutting,
      "Measures of a polyline at cell resolution, with the per-cell profile (flat cells, entry and "
      "exit arc length s0/s1, U; s0 == s1 for a cell the path only touches).");

  m.def(
      "reduce_path",
      [](const GridSpec& g, const FArray& u, const pyb::handle& waypoints, double u_min, bool reachable_only,
         bool corner_cutting) {
        const PlanMap map = map_view(g, u, "ikpi");
        require(std::isfinite(u_min) && u_min >= 0, "u_min: must be a finite number >= 0");
        return points_array(reduce_path(map, as_points(waypoints, "waypoints"),
                                        passability_threshold(!reachable_only, u_min),
                                        traversal_for(corner_cutting)));
      },
      pyb::arg("grid"), pyb::arg("ikpi"), pyb::arg("waypoints"), pyb::arg("u_min") = PlanRequest{}.u_min,
      pyb::arg("reachable_only") = false, pyb::arg("corner_cutting") = PlanRequest{}.corner_cutting,
      "Point reduction: keeps the endpoints and, greedily, the farthest waypoint reachable by a "
      "straight segment through cells with U >= u_min (or any reachable cell if reachable_only).");

  m.def(
      "voxel_traversal",
      [](const GridSpec& g, const pyb::handle& p0, const pyb::handle& p1, bool corner_cutting) {
        std::vector<std::int64_t> cells;
        std::vector<double> t0s, t1s;
        const bool inside = traverse_segment(g, as_point(p0, "p0"), as_point(p1, "p1"), traversal_for(corner_cutting),
                                             [&](const Index3& i, std::int64_t, double t0, double t1) {
                                               cells.insert(cells.end(), i.begin(), i.end());
                                               t0s.push_back(t0);
                                               t1s.push_back(t1);
                                               return true;
                                             });
        pyb::array_t<std::int64_t> c({static_cast<pyb::ssize_t>(t0s.size()), pyb::ssize_t(3)});
        std::copy(cells.begin(), cells.end(), c.mutable_data());
        return pyb::make_tuple(c, pyb::array_t<double>(t0s.size(), t0s.data()),
                               pyb::array_t<double>(t1s.size(), t1s.data()), inside);
      },
      pyb::arg("grid"), pyb::arg("p0"), pyb::arg("p1"), pyb::arg("corner_cutting") = false,
      "Cells (k, 3) the segment p0→p1 traverses, in order, their parameter intervals t0, t1 and "
      "whether both endpoints lie in the grid box. Default: every cell whose closed box the "
      "segment touches (t0 == t1 where it only touches a face, edge or corner); corner_cutting: "
      "only the cells whose interior it crosses (Amanatides & Woo).");
}
