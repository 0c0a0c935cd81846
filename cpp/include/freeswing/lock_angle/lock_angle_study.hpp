#pragma once
// The optimal locked angle of the failed joint (docs/method.md §3, paper §2.2 Steps 1–9).
//
//  A: sweep θk over its range by `step`; every IK solution of the arm with joint k locked at θk
//     that keeps the end-effector pose at failure. A self-motion continuum at θk is one member:
//     its sample nearest the configuration at failure (docs/method.md §3 step 1).
//  B: members of A with w > w_min, κ < κ_max, s > s_min (degraded indices, docs/method.md §2).
//  C: the distinct θk of B.
//  For each θk in C: Monte Carlo degraded workspace (healthy joints uniform in their limits),
//  rasterized on ONE common grid; volume = occupied cells · cell³, for `seeds` seeds (mean and
//  spread). All candidates share each seed's random stream (common random numbers).
//  θk* = argmax of the mean volume, except that candidates within `tie_sigma` spreads of the
//  best are tied. Among the tied angles and their B configurations the choice (`choose`) is by
//  default the least joint motion from the configuration the arm is in once the passive joint
//  is braked (the arm's own IK branch: a configuration on another branch is reached only by
//  sweeping the end-effector far from its pose), then the best IKPI; `Ikpi` reverses the order.
//  Joint motion = Euclidean norm of the joint differences, each taken the short way within the
//  joint's limits (joint_limits.hpp). Before the adjustment the post-brake configuration is
//  estimated as the configuration at failure with the failed joint at the candidate angle.
//  Convergence (past the paper): optionally double the samples of every candidate until the
//  leading volume changes by less than `converge_tol` (relative) or max_samples is reached.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "freeswing/core/robot.hpp"

#include "freeswing/core/grid.hpp"
#include "freeswing/core/joint_limits.hpp"
#include "freeswing/dwwikp/ikpi.hpp"
#include "freeswing/core/kinematics.hpp"
#include "freeswing/core/units.hpp"
#include "freeswing/ik/ik.hpp"

namespace freeswing {

class CollisionWorld;

enum class ChooseRule { Nearest, Ikpi };
ChooseRule parse_choose_rule(const std::string& s);  // "nearest" | "ikpi"
const char* to_string(ChooseRule r);

// Set B from set A (Step 2). Absolute: the paper's filter w > w_min, κ < κ_max, s > s_min with
// given values (the paper's 100 / 9 / 0.85 suit its 17 m arm only: w and s carry the arm's
// units). TopFraction (default, any arm): the configurations of set A that are best on all three
// indices at once — ranked by their worst percentile within A over the three indices, the best
// `top_fraction` of A (at least one; ties kept). That is the filter w ≥ w*, κ ≤ κ*, s ≥ s* with
// the three thresholds at one common percentile of A, reported in LockAngleResult::thresholds.
// Relative (the default, any arm; docs/lock_angle.md "The choice"): every member of set A whose
// three indices are each within `relative_margin` of set A's best — w ≥ (1 − m)·max w,
// s ≥ (1 − m)·max s, κ ≤ min κ / (1 − m) — so that no configuration as good as the arm's own is
// thrown out merely because many others are good too (the top fraction's failing). With a
// collision world, the members of B that collide then leave it.
enum class ThresholdRule { TopFraction, Absolute, Relative };
const char* to_string(ThresholdRule r);

struct LockAngleOptions {
  double step = kRadPerDeg;         // rad
  // Default sweep: the joint's limits; a range over one turn is swept over one turn only,
  // [−180°, 180°] when the limits contain it (the paper), else [lower, lower + 360°].
  bool has_range = false;
  double range_lo = -M_PI, range_hi = M_PI;
  ThresholdRule threshold_rule = ThresholdRule::Relative;
  double relative_margin = 0.25;    // Relative rule: each index within this fraction of set A's best
  // Relative rule: the configuration at failure's branch competes too — at the swept angle
  // nearest its own and at every angle of set C, the member of set A nearest it (least joint
  // motion) joins set B when each index is within branch_margin of set A's best (not near a
  // singularity). 0 = off.
  double branch_margin = 0.75;
  double top_fraction = 0.1;        // TopFraction rule
  double w_min = 100, kappa_max = 9, s_min = 0.85;  // Absolute rule (the paper's values)
  double char_length = 0;             // docs/method.md §2 scaling of linear rows, 0 = off (paper)
  std::int64_t samples = 0;           // Monte Carlo samples per candidate angle and seed;
                                      // 0 = default_lock_samples(cells of the common grid)
  int seeds = 3;                      // seeds for the volume spread
  std::uint64_t seed = 1;
  double cell = 0;                    // m, common grid cell; 0 = default_cell(arm_reach(robot))
  IkOptions ik;                       // options of the locked-arm IK of set A
  double tie_sigma = 2.0;             // candidates within this many spreads of the best tie
  ChooseRule choose = ChooseRule::Nearest;
  std::int64_t ikpi_samples = 20000;  // samples for the IKPI normalization of the tie-break
  bool converge = false;
  double converge_tol = 0.01;
  std::int64_t max_samples = 3200000;
  double memory_cap_bytes = 2e9;
  std::function<void(const char* stage, double fraction)> progress;
  // Obstacles and self-collision (docs/collision.md): a member of set A that collides is kept in
  // set A (marked) but never enters set B. Null or inactive: nothing is checked.
  const CollisionWorld* collision = nullptr;
  // The lock angles the adjustment can bring the passive joint to rest at, as [lo, hi] intervals
  // (rad; docs/lock_angle.md). Empty = unknown: every angle counts as reachable. A candidate
  // outside every band is marked unreachable and is not chosen while a reachable angle ties.
  std::vector<std::pair<double, double>> reachable_bands;
  // When set, the study calls it once, only if set B is not empty, and uses what it returns as
  // reachable_bands: the treatment's bands cost dynamics simulations, wasted on a study that ends
  // with an empty set B (most rows of a mission atlas).
  std::function<std::vector<std::pair<double, double>>()> reachable_bands_on_demand;
  // The speed and acceleration limits of the time to reach a configuration (n() == 0:
  // motion_limits(robot), the robot file's and the documented defaults).
  MotionLimits limits;
};

// True when `angle` (rad) lies in one of the bands (within kLimitTolerance), or there are none.
bool in_reachable_bands(const std::vector<std::pair<double, double>>& bands, double angle);

struct LockConfiguration {
  int angle_index = 0;      // into LockAngleResult::angles
  Eigen::VectorXd q;        // rad, full n-vector
  // A self-motion continuum at this angle (IkSolutions::continuum) is ONE member of set A, its
  // family (docs/method.md §3 step 1): q is the family's sample nearest the configuration at
  // failure (the first that does not collide, if any), and its indices are that sample's.
  bool continuum = false;
  int family_samples = 1;   // the IK samples this member stands for (1: an isolated solution)
  bool collides = false;    // against LockAngleOptions::collision
  DegradedIndices indices;
  bool in_b = false;
  // Set for the B members of tied angles by the choice:
  double ikpi = NAN;        // IKPI (normalization of LockAngleResult::ikpi_normalization)
  double motion = NAN;      // rad, joint motion from the (estimated or actual) post-brake configuration
  double time = NAN;        // s, the synchronised rest-to-rest move of the healthy joints over that
                            // motion within their speed and acceleration limits (healthy stage)
  bool pareto = false;      // in the Pareto set of the choice (LockAngleResult::pareto)
};

struct LockCandidate {
  double angle = 0;               // rad
  double angle_deg = 0;           // deg, the sweep grid's own value (round(k·step, 10)): outputs use it
  std::vector<double> volumes;    // m³ per seed
  double volume = 0;              // m³, mean over seeds
  double volume_std = 0;          // m³, sample std over seeds (0 for one seed)
  std::vector<int> configurations;  // indices into set_a of its B members
  double best_ikpi = NAN;         // of its B members (set for tied candidates)
  int best_configuration = -1;    // index into set_a
  bool tied = false;
  bool reachable = true;          // inside LockAngleOptions::reachable_bands (or none were given)
};

struct ConvergencePoint {
  std::int64_t samples;
  double best_volume;   // m³, mean over seeds, of the leading candidate at this count
  double best_angle;    // rad
};

struct LockAngleResult {
  bool ok = false;
  std::string message;                  // why no angle (set B empty, pose unreachable, …)
  int locked = 0;                       // 0-based
  std::vector<double> angles;           // the sweep (rad)
  std::vector<double> angles_deg;       // the same in degrees, the grid's own values (outputs use these)
  std::vector<LockConfiguration> set_a;
  int set_a_count = 0, set_b_count = 0, set_c_count = 0;
  // Members of A that are continuum families, and the IK solutions before each family was
  // counted once (= set_a_count on an arm without a continuum).
  int set_a_families = 0, set_a_samples = 0;
  // Members of A that collide; of those, how many pass the thresholds (left out of B for it).
  int set_a_colliding = 0, set_b_colliding = 0;
  std::vector<LockCandidate> candidates;  // set C, in sweep order
  GridSpec grid;
  std::int64_t samples = 0;             // per candidate and seed (after convergence)
  int seeds = 0;                        // seeds of the volume spread
  int best = -1;                        // index into candidates
  double best_angle = NAN;              // rad
  Eigen::VectorXd best_q;               // rad
  ChooseRule rule = ChooseRule::Nearest;
  int best_configuration = -1;          // index into set_a: the winner
  int other_rule_configuration = -1;    // index into set_a: the winner under the other rule
  // The choice's trade-off: the competing configurations (B members of the tied angles; only the
  // reachable ones when one ties) that no other competitor dominates on (volume ↑, IKPI ↑,
  // motion ↓, time ↓). The winner is always one of them. Indices into set_a, in set order.
  std::vector<int> pareto;
  bool reachable_bands_given = false;   // LockAngleOptions::reachable_bands was not empty
  bool chose_unreachable = false;       // no reachable angle tied: the winner is unreachable
  bool from_braked = false;             // the motion is from the actual post-brake configuration
  Eigen::VectorXd motion_from;          // rad, the configuration the motion is measured from
  IkpiNormalization ikpi_normalization;
  std::vector<ConvergencePoint> convergence;
  // The best by each single index over set A (for the message when B is empty).
  int best_by_w = -1, best_by_kappa = -1, best_by_s = -1;  // indices into set_a
  // The thresholds that made set B: the given ones (Absolute), or those the rule found.
  ThresholdRule threshold_rule = ThresholdRule::TopFraction;
  double top_fraction = NAN;  // the rule's share of set A (TopFraction)
  double relative_margin = NAN;  // the rule's margin (Relative)
  double branch_margin = NAN;    // the branch's floor (Relative), and the members it added to B
  int branch_added = 0;
  double w_min = NAN, kappa_max = NAN, s_min = NAN;
  double time_ik = 0, time_volume = 0, time_total = 0;     // s
};

// Step 6 alone: (re)choose θk* and its configuration among the candidates with lo ≤ θ ≤ hi (rad)
// — e.g. the angles the adjustment can actually reach. q_from: the configuration the motion is
// measured from; braked = false: the configuration at failure, its failed-joint entry replaced by
// each candidate's angle (the estimate before the adjustment); true: the actual post-brake
// configuration (the failed joint's difference counts). Returns false (res.ok = false) if no
// candidate is in the interval.
bool choose_lock_angle(const Robot& robot, LockAngleResult& res, const Eigen::VectorXd& q_from,
                       const LockAngleOptions& opt, double lo, double hi, bool braked = false);

// An angle (rad) in degrees as outputs print it: the sweep grid's own value when it is one of the
// swept angles, else its degrees rounded to 10 decimals.
double grid_deg(const LockAngleResult& res, double angle);

LockAngleResult lock_angle_study(const Robot& robot, int locked, const Frame& pose,
                                 const Eigen::VectorXd& q_failure, const LockAngleOptions& opt);

}  // namespace freeswing
