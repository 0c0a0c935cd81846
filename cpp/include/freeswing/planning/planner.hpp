#pragma once
// Fault-tolerant path planning on a DWWIKP map (docs/method.md §7, paper §4.2): every planner
// behind one interface, found by name in a registry that also says what each planner does
// (PlannerSpec) and which parameters of its own it takes (in the style of OMPL's ParamSet). A new
// planner is one file in cpp/src/planning/ (a Planner subclass and a factory function) plus one
// entry in planner_registry.cpp.
//
// The map is a GridSpec plus one float per cell (U_e, the IKPI; NaN = unreachable). Planners see
// a passability threshold `lo`: a cell (or a point in it) is passable iff U >= lo. The
// traditional A* uses lo = -inf (every reachable cell); the IKPI-constrained planners use
// lo = u_min (or the smallest positive float when u_min = 0, so that r / U stays finite).
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/grid.hpp"
#include "freeswing/core/registry.hpp"
#include "freeswing/planning/voxel_traversal.hpp"

namespace freeswing {

class Robot;           // freeswing/core/robot.hpp
class CollisionWorld;  // freeswing/collision/collision_world.hpp

// The locked arm, for the joint-space planners (`ompl-joint:*`): they plan in the n − 1 free
// joints from q_start (whose end-effector is the request's start) to an IK solution of the
// locked arm at the goal with `attitude`, every state and motion checked in `collision`.
struct JointSpaceContext {
  const Robot* robot = nullptr;
  int locked = -1;                                        // 0-based
  Eigen::VectorXd q_start;                                // rad, n angles
  Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity(); // of the goal pose
  const CollisionWorld* collision = nullptr;              // null: joint limits only
};

// The planner of the treatment and of plan() when none is named.
inline constexpr const char* kDefaultPlanner = "astar-ikpi";

// A non-owning view of a map: u has grid.size() floats in the grid's C order.
struct PlanMap {
  GridSpec grid;
  const float* u = nullptr;
};

struct PlanRequest {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  // m, in the map's frame
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double r = 5.0;            // cost coefficient of the IKPI term r / U (paper: 5)
  double u_min = 1.2;        // minimum admissible IKPI (paper: 1.2)
  bool reduce = false;       // apply point reduction (paper §4.2.3) to the found path
  // false (default): a diagonal move or a reduced segment may pass a face, edge or corner only if
  // every cell sharing it is passable, and the measures count every touched cell; true: the
  // paper's corner cutting (only the cells whose interior the path crosses).
  bool corner_cutting = false;
  std::uint64_t seed = 0;    // for sampling-based planners
  double time_limit = 1.0;   // s, planning time of the sampling-based planners (they use all of it)
  // bytes of search state a grid planner may allocate: the default run budget (2 GiB, or half
  // the physical memory when that is less)
  double memory_cap = caps::default_memory_budget();
  // The planner's own parameters by name (PlannerSpec::params), as text like OMPL's ParamSet;
  // unknown names and bad values are an InputError naming them.
  std::map<std::string, std::string> params;
  const JointSpaceContext* joint = nullptr;  // required by the joint-space planners
};

// What a planner returns before the common post-processing.
struct PlannerOutput {
  bool found = false;
  std::string status;                       // human-readable: "exact solution", "no path", …
  std::vector<Eigen::Vector3d> waypoints;   // start … goal (m)
  double search_cost = 0;                   // the planner's own objective for this path
  std::int64_t expansions = 0;              // A*: cells expanded; OMPL: vertices in its graph
  double state_bytes_per_cell = 0;          // grid planners: peak search memory / map cells
  std::vector<Eigen::VectorXd> joint_path;  // joint-space planners: start … goal (rad)
  double last_check_s = NAN;                // see PlanResult
};

// The common result, filled by plan(): every planner's path measured the same way.
struct PlanResult {
  std::string planner;
  PlanRequest request;                      // what was asked
  // Non-empty: the start or goal cannot be used on this map (outside it, in an unreachable cell,
  // below u_min): no search ran, found = false. A finding about the degraded arm, not bad input
  // (plan() throws InputError only for a malformed request).
  std::string infeasible;
  bool found = false;
  std::string status;
  std::vector<Eigen::Vector3d> waypoints;   // after reduction when requested
  std::size_t raw_waypoints = 0;            // count before reduction
  // Joint-space planners: the configurations start … goal (rad); `waypoints` is then the
  // end-effector's path through them (joint steps of at most 1°). Empty for Cartesian planners.
  std::vector<Eigen::VectorXd> joint_path;
  double length_m = 0;                      // polyline length
  double cost = 0;                          // ∫ (1 + r/U) ds along the returned path (comparable)
  double search_cost = 0;                   // the planner's own objective (before reduction)
  double min_ikpi = 0, mean_ikpi = 0;       // over the cells the path traverses (reachable ones)
  std::int64_t cells_passed = 0;            // cells traversed (touched, unless corner cutting)
  std::int64_t cells_below_u_min = 0;       // of those, U < u_min or unreachable
  std::int64_t cells_unreachable = 0;       // of those, NaN
  std::int64_t expansions = 0;
  double state_bytes_per_cell = 0;
  double time_s = 0;                        // the planner's search
  double reduce_time_s = 0;                 // point reduction
  // Joint-space planners with collision checking: when the last collision check began, s after
  // the planner started (never after time_limit); NaN when none ran.
  double last_check_s = NAN;
};

class Planner {
 public:
  virtual ~Planner() = default;
  // Inputs are validated by plan() (including req.params against the spec); lo is the
  // passability threshold (see above). Must return (found = false) rather than throw when there
  // is no path, within bounded time and memory.
  virtual PlannerOutput solve(const PlanMap& map, const PlanRequest& req, float lo) = 0;
};

// One parameter of a planner's own, as OMPL's ParamSet lists them.
struct PlannerParam {
  std::string name;
  std::string default_value;  // as text
  std::string range;          // OMPL's range suggestion ("lo:step:hi", "0,1", or "")
};

// What a planner does, so that callers never guess from its name.
struct PlannerSpec {
  std::string name;
  std::string description;
  bool honours_u_min = true;         // cells below u_min are impassable; start/goal below it refused
  bool uses_time_limit = false;      // an anytime sampler: it runs for the whole time_limit
  bool proves_infeasibility = false; // found = false means no path exists (complete search),
                                     // not "none found in time"
  bool joint_space = false;          // plans in the locked arm's joint space: needs
                                     // PlanRequest::joint; no point reduction
  std::vector<PlannerParam> params;
};

using PlannerInfo = RegistryEntry<PlannerSpec, Planner>;

const std::vector<PlannerInfo>& planner_registry();
std::vector<std::string> planner_names();
// Throws InputError naming the known planners when `name` is not registered.
const PlannerInfo& find_planner(const std::string& name);
// Adds a planner at run time (a plugin, a test), or replaces the one of the same name. Not
// thread-safe: register before any stage runs.
void register_planner(PlannerInfo info);

// Validates map and request (InputError naming start/goal/r/u_min/… and what is wrong), runs the
// planner, reduces the path if asked, and measures the result along the path.
PlanResult plan(const std::string& planner, const PlanMap& map, const PlanRequest& req);

// Passability threshold for a planner kind (see the header comment).
float passability_threshold(bool constrained, double u_min);

// Checks that every cell is NaN or a finite value >= 0; throws InputError naming `what`.
void validate_map(const PlanMap& map, const std::string& what = "ikpi");

// Path measures along a polyline, at cell resolution (exact voxel traversal of each segment, in
// `mode`: by default every cell a segment touches, faces, edges and corners included).
struct PathProfile {
  std::vector<std::int64_t> cells;          // flat indices; a cell met again where it was left merges
  std::vector<double> s0, s1;               // arc length (m) at entry and exit (equal: touched only)
  std::vector<float> u;                     // U of each (NaN = unreachable)
};
struct PathMeasures {
  double length_m = 0, cost = 0, min_ikpi = 0, mean_ikpi = 0;
  std::int64_t cells_passed = 0, cells_below_u_min = 0, cells_unreachable = 0;
  bool inside = true;                       // false if a waypoint lies outside the map
};
PathMeasures measure_path(const PlanMap& map, const std::vector<Eigen::Vector3d>& path, double r,
                          double u_min, PathProfile* profile = nullptr,
                          Traversal mode = Traversal::Conservative);

// Point reduction (paper §4.2.3): from each kept point, jump to the farthest later waypoint whose
// straight segment traverses (in `mode`) only passable cells (U >= lo); keeps the endpoints; never
// adds points.
std::vector<Eigen::Vector3d> reduce_path(const PlanMap& map, const std::vector<Eigen::Vector3d>& path,
                                         float lo, Traversal mode = Traversal::Conservative);

}  // namespace freeswing
