// Path planning on DWWIKP maps: the planner registry, plan(), path measures, point reduction and
// the voxel traversal (exposed for tests and plots).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "freeswing/planning/planner.hpp"
#include "freeswing/planning/voxel_traversal.hpp"
#include "bindings.hpp"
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

}  // namespace

void bind_planning(pybind11::module_& m) {
  m.def("planners", [] {
    pyb::list out;
    for (const auto& p : planner_registry()) {
      pyb::dict d;
      d["name"] = p.name;
      d["description"] = p.description;
      out.append(d);
    }
    return out;
  }, "The registered planners: a list of {name, description}.");

  m.def(
      "plan",
      [](const std::string& planner, const GridSpec& g, const FArray& u, const pyb::handle& start,
         const pyb::handle& goal, double r, double u_min, bool reduce, std::uint64_t seed, double time_limit,
         double memory_cap, bool corner_cutting, const pyb::object& arm) {
        const PlanMap map = map_view(g, u, "ikpi");
        PlanRequest q;
        // Joint-space planners: arm = (robot, failed_joint, q_start, attitude, CollisionWorld|None).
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
        q.start = as_point(start, "start");
        q.goal = as_point(goal, "goal");
        q.r = r;
        q.u_min = u_min;
        q.reduce = reduce;
        q.seed = seed;
        q.time_limit = time_limit;
        q.memory_cap = caps::memory_budget(memory_cap, "memory_cap");
        q.corner_cutting = corner_cutting;
        PlanResult res;
        {
          pyb::gil_scoped_release nogil;
          res = plan(planner, map, q);
        }
        pyb::dict d;
        d["planner"] = res.planner;
        d["found"] = res.found;
        d["status"] = res.status;
        d["waypoints"] = points_array(res.waypoints);
        d["raw_waypoints"] = res.raw_waypoints;
        d["length_m"] = res.length_m;
        d["cost"] = res.cost;
        d["search_cost"] = res.search_cost;
        d["min_ikpi"] = res.min_ikpi;
        d["mean_ikpi"] = res.mean_ikpi;
        d["cells_passed"] = res.cells_passed;
        d["cells_below_u_min"] = res.cells_below_u_min;
        d["cells_unreachable"] = res.cells_unreachable;
        d["expansions"] = res.expansions;
        d["state_bytes_per_cell"] = res.state_bytes_per_cell;
        d["time_s"] = res.time_s;
        d["reduce_time_s"] = res.reduce_time_s;
        if (!res.joint_path.empty()) {
          DArray jp(std::vector<pyb::ssize_t>{static_cast<pyb::ssize_t>(res.joint_path.size()),
                                              static_cast<pyb::ssize_t>(res.joint_path[0].size())});
          for (size_t k = 0; k < res.joint_path.size(); ++k)
            for (int i = 0; i < res.joint_path[k].size(); ++i) jp.mutable_at(k, i) = res.joint_path[k](i);
          d["joint_path"] = jp;
        }
        return d;
      },
      pyb::arg("planner"), pyb::arg("grid"), pyb::arg("ikpi"), pyb::arg("start"), pyb::arg("goal"),
      pyb::arg("r") = 5.0, pyb::arg("u_min") = 1.2, pyb::arg("reduce") = false, pyb::arg("seed") = 0,
      pyb::arg("time_limit") = 1.0, pyb::arg("memory_cap") = 4.0 * (1u << 30),
      pyb::arg("corner_cutting") = false, pyb::arg("arm") = pyb::none(),
      "Plan from start to goal on the map (grid, ikpi); returns a dict (see docs/planning.md). "
      "The joint-space planners (ompl-joint:*) need arm = (robot, failed_joint, q_start, "
      "attitude, CollisionWorld or None). "
      "corner_cutting=False (default): a diagonal move or reduced segment may pass a face, edge or "
      "corner only if every cell sharing it is passable, and the measures count every touched "
      "cell; True: the paper's corner cutting.");

  m.def(
      "measure_path",
      [](const GridSpec& g, const FArray& u, const pyb::handle& waypoints, double r, double u_min,
         bool corner_cutting) {
        const PlanMap map = map_view(g, u, "ikpi");
        const auto path = as_points(waypoints, "waypoints");
        PathProfile prof;
        const PathMeasures pm = measure_path(map, path, r, u_min, &prof, traversal_for(corner_cutting));
        pyb::dict d;
        d["length_m"] = pm.length_m;
        d["cost"] = pm.cost;
        d["min_ikpi"] = pm.min_ikpi;
        d["mean_ikpi"] = pm.mean_ikpi;
        d["cells_passed"] = pm.cells_passed;
        d["cells_below_u_min"] = pm.cells_below_u_min;
        d["cells_unreachable"] = pm.cells_unreachable;
        d["inside"] = pm.inside;
        pyb::array_t<std::int64_t> cells(static_cast<pyb::ssize_t>(prof.cells.size()));
        std::copy(prof.cells.begin(), prof.cells.end(), cells.mutable_data());
        d["cells"] = cells;
        d["s0"] = pyb::array_t<double>(prof.s0.size(), prof.s0.data());
        d["s1"] = pyb::array_t<double>(prof.s1.size(), prof.s1.data());
        d["u"] = pyb::array_t<float>(prof.u.size(), prof.u.data());
        return d;
      },
      pyb::arg("grid"), pyb::arg("ikpi"), pyb::arg("waypoints"), pyb::arg("r") = 5.0, pyb::arg("u_min") = 1.2,
      pyb::arg("corner_cutting") = false,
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
      pyb::arg("grid"), pyb::arg("ikpi"), pyb::arg("waypoints"), pyb::arg("u_min") = 1.2,
      pyb::arg("reachable_only") = false, pyb::arg("corner_cutting") = false,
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
