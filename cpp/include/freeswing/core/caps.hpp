#pragma once
// Caps on the work and memory a user value can ask for. Every count derived from a user value
// (sweep angles, samples, seeds, simulation steps, trajectory points, cells) is computed in
// floating point (no integer overflow) and checked against its cap here before the work starts;
// a count above its cap is an InputError naming the field. The README's "Reliability" section
// lists the same numbers.
#include <string>

namespace freeswing::caps {

constexpr double kLockAngles = 1e5;          // lock-angle sweep: (range / step) + 1
constexpr double kLockSamples = 1e8;         // Monte Carlo samples per candidate angle and seed
constexpr double kLockSeeds = 1000;          // seeds of the volume spread
constexpr double kLockSampleWork = 1e9;      // samples × seeds (one FK each)
constexpr double kMapSamples = 1e9;          // DWWIKP Monte Carlo samples
constexpr double kGridCells = 2147483647.0;  // cells of any voxel grid (2^31 − 1)
constexpr double kSimulationSteps = 2e6;     // t_max / dt of each adjustment simulation
constexpr double kTrajectoryPoints = 1e6;    // dense IK points (length / ds) of a trajectory
constexpr double kTrajectorySamples = 1e6;   // output samples (duration / dt) of a trajectory
constexpr double kPlanningR = 1e6;           // IKPI cost coefficient r (float search costs)
constexpr double kLength = 1e4;              // m: any length in a robot or scenario file
constexpr double kMass = 1e9;                // kg (and kg·m² for inertias)
constexpr double kUrdfBytes = 16e6;          // URDF text size
constexpr int kUrdfDepth = 200;              // URDF element nesting depth
constexpr double kUrdfLinks = 1000;          // links of a URDF tree (the tree walks recurse per link)
constexpr double kMeshBytes = 64e6;          // collision mesh file size (STL, OBJ, DAE, ...)
constexpr double kYamlBytes = 16e6;          // robot / scenario YAML text size
constexpr double kReadSeconds = 30;          // deadline to read one input file whole
constexpr int kMaxThreads = 256;             // threads of the batched C++ loops (set_num_threads)

// `count` (computed in double by the caller) must be finite and <= cap; otherwise InputError
// "<field>: <what> would be <count>, above the cap of <cap>".
void check_count(double count, double cap, const std::string& field, const std::string& what);

// Physical memory of this machine in bytes (the smaller of RAM and a cgroup memory limit).
double physical_memory_bytes();

// The run's memory budget: `requested` bytes, refused (InputError naming `field`) if it is not
// positive or exceeds the machine's physical memory.
double memory_budget(double requested_bytes, const std::string& field = "memory_cap");

// Default budget of a run: 2 GiB, or half the physical memory when that is less.
double default_memory_budget();

}  // namespace freeswing::caps
