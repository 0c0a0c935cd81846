#pragma once
// Every inverse-kinematics solution of a 7-joint arm with one joint locked (docs/method.md §3 step 1),
// or of any 6-joint chain. See docs/ik.md for the method, its completeness and its cost.
//
// The locked joint is fused into its neighbours, giving a ReducedChain of 6 free joints
//   T(u) = A0 · Rz(u1) · A1 · … · Rz(u6) · A6
// in the canonical form of robot.hpp. A LockedIk plan, built once per (chain, locked angle),
// picks the method from the chain's geometry:
//   - ClosedForm ("three_parallel"): three consecutive parallel axes with one joint before and
//     two after them (or the reverse): a trigonometric quartic in one joint, then a planar 3R;
//   - SphericalWrist: the last (or first) three axes meet at one point: Pieper's decoupling into
//     a 3R positioning problem (a quartic or two degree-1 equations) and a 3R orientation;
//   - Sweep: a consecutive parallel pair: 1-D sweep of an end joint, closed-form subproblem per
//     sample, roots of its residual bracketed and refined by Newton;
//   - EndPairSweep: the first (or last) two axes meet at a point: 1-D sweep of the joint at the
//     other end, a 3R positioning closed form per sample, one orientation residual;
//   - MultiStart: any other chain: deterministic seeds + damped Newton + deduplication.
// Every solution is Newton-polished on the 6×6 Jacobian, lies within the joint limits and
// reproduces the pose to `tolerance`. Unreachable pose → no solution, no exception.
#include <cstdint>
#include <vector>

#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/robot.hpp"

namespace freeswing {

enum class IkMethod {
  Auto = 0, ClosedForm = 1, Sweep = 2, MultiStart = 3, SphericalWrist = 4, EndPairSweep = 5,
  General6R = 6
};
// "three_parallel", "parallel_pair_sweep", "multistart", "spherical_wrist", "end_pair_sweep",
// "general_6r".
const char* ik_method_name(IkMethod m);
// True for the methods whose candidates provably contain every solution (closed forms).
bool ik_method_is_closed_form(IkMethod m);

struct IkOptions {
  // Force a method (tests, comparisons); Auto = best available. ClosedForm = either closed form.
  IkMethod method = IkMethod::Auto;
  // Where a joint's limit range exceeds 360° (canadarm2: ±270°), every 2π copy of an angle that
  // lies within the limits is a distinct solution (all_turns = true). false: one copy per joint,
  // the one nearest to the middle of its range.
  bool all_turns = true;
  int sweep_samples = 120;       // Sweep: samples of the swept joint over one turn
  int sweep_formulations = 2;    // Sweep: 2 = sweep from both ends of the chain (union)
  int multistart_seeds = 400;    // MultiStart: number of deterministic seeds
  int continuum_samples = 36;    // a self-motion continuum: samples per free parameter
  double tolerance = 1e-10;      // accepted pose error after polishing (m and rad)
};

// A serial chain with the locked joint fused away; also usable directly for a 6-joint robot.
struct ReducedChain {
  int m = 0;                              // free joints
  Frame A[kMaxJoints + 1];                // fixed transforms A0..Am
  int joint[kMaxJoints] = {};             // robot joint (0-based) of free joint i
  double lower[kMaxJoints] = {}, upper[kMaxJoints] = {};  // limits of free joint i (rad)
  int n = 0;                              // joints of the original robot
  int locked = -1;                        // locked robot joint (0-based), -1 = none
  double locked_angle = 0.0;
};

// Fuses robot joint `locked` (0-based) at `angle`; locked = -1 keeps every joint free.
ReducedChain reduce_chain(const Robot& robot, int locked, double angle);
Frame chain_fk(const ReducedChain& c, const double* u);
// Geometric Jacobian (rows [v; ω], base frame) of the free joints and the end frame.
void chain_jacobian(const ReducedChain& c, const double* u, Eigen::Matrix<double, 6, 6>& J,
                    Frame& ee);
// True when free joints i and i+1 have parallel (or antiparallel) axes for every u.
bool axes_parallel(const ReducedChain& c, int i, double tol = 1e-10);

// Solutions as rows of n angles (the locked joint at its angle).
// What a solve proved about its result.
struct IkStatus {
  IkMethod method = IkMethod::Auto;  // the decomposition used
  // True when the method proves that no solution was missed (a closed form on a non-degenerate
  // pose); false for the numerical searches and for degenerate poses.
  bool complete = false;
  // True when the locked arm has a self-motion manifold at this pose: the rows are then a
  // parameterised sample of it (one family), not isolated solutions.
  bool continuum = false;
};

struct IkSolutions {
  int n = 0;
  std::vector<double> q;            // size() × n, row-major
  IkMethod method = IkMethod::Auto;  // the method that produced them
  bool complete = false, continuum = false;  // see IkStatus
  int size() const { return n ? static_cast<int>(q.size() / n) : 0; }
  const double* operator[](int i) const { return q.data() + static_cast<size_t>(i) * n; }
};

// A reusable plan: chain, chosen method and its precomputed constants, scratch buffers.
// Building one costs ~1 µs; solve() allocates nothing once `out` has grown to its size.
// Not thread-safe: use one plan per thread.
class LockedIk {
 public:
  LockedIk(const Robot& robot, int locked, double angle, const IkOptions& opt = {});
  explicit LockedIk(const ReducedChain& chain, const IkOptions& opt = {});
  ~LockedIk();
  LockedIk(const LockedIk&) = delete;
  LockedIk& operator=(const LockedIk&) = delete;
  LockedIk(LockedIk&&) noexcept;

  // All solutions for `pose` (validated: finite, orthonormal rotation). Returns their count.
  int solve(const Frame& pose, IkSolutions& out);
  // Appends the solutions as rows to `q` without validation (hot loops); returns the count.
  int solve_append(const Frame& pose, std::vector<double>& q);
  // What the last solve proved (method, complete, continuum).
  IkStatus status() const;
  IkMethod method() const;
  const ReducedChain& chain() const;

  struct Impl;

 private:
  Impl* impl_;
};

// Throws InputError naming `argname` unless the pose is finite with an orthonormal rotation.
void check_pose(const Frame& pose, const std::string& argname = "pose");

// One solve: robot joint `locked` (0-based) locked at `angle` (within its limits).
int ik_locked(const Robot& robot, int locked, double angle, const Frame& pose, IkSolutions& out,
              const IkOptions& opt = {});

// Batched, parallel (OpenMP) over N (angle, pose) pairs. Solutions come grouped by input in
// input order, `index[s]` = the input of solution s; identical for any thread count. A plan is
// built per thread and rebuilt only when the angle changes, so one-angle batches (workspace
// maps) and one-pose batches (lock-angle studies) both run at the single-solve speed per item.
struct IkBatch {
  int n = 0;
  std::vector<double> q;               // M × n
  std::vector<std::int64_t> index;     // M
  std::vector<std::uint8_t> method, complete, continuum;  // N: IkStatus per input
  int size() const { return static_cast<int>(index.size()); }
};
void ik_locked_batch(const Robot& robot, int locked, const double* angles, const Frame* poses,
                     std::int64_t N, IkBatch& out, const IkOptions& opt = {});

}  // namespace freeswing
