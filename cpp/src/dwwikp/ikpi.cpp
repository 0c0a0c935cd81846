#include "freeswing/dwwikp/ikpi.hpp"

#include <algorithm>
#include <cmath>

#include "freeswing/core/error.hpp"

namespace freeswing {

namespace {

void check_range(const IndexRange& r, const char* name) {
  require(std::isfinite(r.lo) && std::isfinite(r.hi) && r.hi > r.lo,
          std::string("ranges.") + name + ": need finite lo < hi, got [" + std::to_string(r.lo) +
              ", " + std::to_string(r.hi) + "]");
}

}  // namespace

void IkpiNormalization::validate() const {
  check_range(manipulability, "manipulability");
  check_range(condition_number, "condition_number");
  check_range(min_singular_value, "min_singular_value");
  if (kappa_scale == KappaScale::Log)
    require(condition_number.lo > 0, "ranges.condition_number: lo must be > 0 on the log scale");
}

void IndexRangeAccumulator::add(const DegradedIndices& d) {
  w_lo = std::min(w_lo, d.manipulability);
  w_hi = std::max(w_hi, d.manipulability);
  if (std::isfinite(d.condition_number)) {
    k_lo = std::min(k_lo, d.condition_number);
    k_hi = std::max(k_hi, d.condition_number);
  }
  s_lo = std::min(s_lo, d.min_singular_value);
  s_hi = std::max(s_hi, d.min_singular_value);
  ++count;
}

void IndexRangeAccumulator::merge(const IndexRangeAccumulator& o) {
  w_lo = std::min(w_lo, o.w_lo);
  w_hi = std::max(w_hi, o.w_hi);
  k_lo = std::min(k_lo, o.k_lo);
  k_hi = std::max(k_hi, o.k_hi);
  s_lo = std::min(s_lo, o.s_lo);
  s_hi = std::max(s_hi, o.s_hi);
  count += o.count;
}

IkpiNormalization IndexRangeAccumulator::normalization(KappaScale scale) const {
  require(count >= 2, "samples: need at least 2 samples to take the index ranges from them");
  IkpiNormalization n;
  n.manipulability = {w_lo, w_hi};
  n.condition_number = {k_lo, k_hi};
  n.min_singular_value = {s_lo, s_hi};
  n.kappa_scale = scale;
  try {
    n.validate();
  } catch (const InputError& e) {
    throw InputError(std::string("samples: the sampled index ranges are degenerate (") + e.what() +
                     "); give the ranges explicitly");
  }
  return n;
}

double normalize(double x, const IndexRange& r) {
  const double t = (x - r.lo) / (r.hi - r.lo);
  return t <= 0 ? 0.0 : (t >= 1 ? 1.0 : t);  // also maps +inf to 1
}

double ikpi(const DegradedIndices& d, const IkpiNormalization& n) {
  double nk;
  if (n.kappa_scale == KappaScale::Log) {
    const double k = d.condition_number;
    nk = k <= n.condition_number.lo
             ? 0.0
             : normalize(std::log(k), {std::log(n.condition_number.lo), std::log(n.condition_number.hi)});
  } else {
    nk = normalize(d.condition_number, n.condition_number);
  }
  return normalize(d.manipulability, n.manipulability) +
         normalize(d.min_singular_value, n.min_singular_value) + (1.0 - nk);
}

void ikpi_batch(const double* w, const double* kappa, const double* smin, std::int64_t N,
                const IkpiNormalization& n, double* u) {
#pragma omp parallel for schedule(static)
  for (std::int64_t k = 0; k < N; ++k) u[k] = ikpi({w[k], kappa[k], smin[k]}, n);
}

}  // namespace freeswing
