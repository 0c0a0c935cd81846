#pragma once
// Integrated kinematics performance index (docs/method.md §6, paper Eqs. 24–26):
//   N(x) = clamp((x − lo) / (hi − lo), 0, 1),   u = N(w_f) + N(s_f) + (1 − N(κ_f)) ∈ [0, 3],
// higher is better. κ spans orders of magnitude (≈ 6 … 1e8 on the reference arm with J2 locked),
// so by default N is taken of log κ over [log lo, log hi]; KappaScale::Linear is the paper's
// literal form. κ = +∞ (a singularity) gives N = 1, so the κ term is 0.
//
// Ranges come from the user or from a sample set: this project's convention is the min and max
// of the set (κ's max over its finite values). On the reference arm that convention reproduces
// the figures measured in docs/method.md §6 and docs/dwwikp.md.
#include <cmath>
#include <cstdint>

#include "freeswing/core/indices.hpp"

namespace freeswing {

struct IndexRange {
  double lo = 0.0;
  double hi = 1.0;
};

enum class KappaScale { Log, Linear };

struct IkpiNormalization {
  IndexRange manipulability;
  IndexRange condition_number;  // in κ units, also for the log scale (log is taken inside)
  IndexRange min_singular_value;
  KappaScale kappa_scale = KappaScale::Log;

  // Throws InputError (naming the index) unless every range is finite with hi > lo, and κ's
  // lo > 0 on the log scale.
  void validate() const;
};

// Running min/max of the three indices over a sample set; merge() is exact and
// order-independent, so per-thread partial ranges combine to the same result.
struct IndexRangeAccumulator {
  double w_lo = INFINITY, w_hi = -INFINITY;
  double k_lo = INFINITY, k_hi = -INFINITY;  // finite κ only
  double s_lo = INFINITY, s_hi = -INFINITY;
  std::int64_t count = 0;

  void add(const DegradedIndices& d);
  void merge(const IndexRangeAccumulator& o);
  // The normalization over [min, max] of the samples; InputError if a range is empty or flat.
  IkpiNormalization normalization(KappaScale scale) const;
};

double normalize(double x, const IndexRange& r);  // clamp((x − lo)/(hi − lo), 0, 1)

double ikpi(const DegradedIndices& d, const IkpiNormalization& n);

// Batched: u[k] from w[k], kappa[k], smin[k] (parallel; n must be validated).
void ikpi_batch(const double* w, const double* kappa, const double* smin, std::int64_t N,
                const IkpiNormalization& n, double* u);

}  // namespace freeswing
