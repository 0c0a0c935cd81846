#include "freeswing/core/grid.hpp"

#include <cmath>
#include <sstream>

#include "freeswing/core/error.hpp"

namespace freeswing {

bool GridSpec::locate(const Eigen::Vector3d& p, Index3& out) const {
  for (int a = 0; a < 3; ++a) {
    const double u = (p(a) - origin(a)) / cell;
    if (!(u >= 0.0) || u >= static_cast<double>(shape[a])) return false;  // also rejects NaN
    out[a] = static_cast<std::int64_t>(u);
  }
  return true;
}

GridSpec GridSpec::covering(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cell) {
  require(lo.allFinite() && hi.allFinite(), "box: must be finite");
  require((hi.array() > lo.array()).all(), "box: each max must exceed its min");
  require(std::isfinite(cell) && cell > 0, "cell: must be a positive length (m)");
  GridSpec g;
  g.origin = lo;
  g.cell = cell;
  for (int a = 0; a < 3; ++a) {
    const double cells = (hi(a) - lo(a)) / cell;
    require(cells < 1e7, "cell: too small for the box (more than 1e7 cells along an axis)");
    g.shape[a] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(cells - 1e-9)));
  }
  return g;
}

void GridSpec::check_memory(double bytes_per_cell, double cap_bytes, const std::string& what) const {
  const double need = static_cast<double>(shape[0]) * shape[1] * shape[2] * bytes_per_cell;
  if (need > cap_bytes) {
    std::ostringstream s;
    s << what << ": the grid " << shape[0] << " x " << shape[1] << " x " << shape[2]
      << " needs " << need / (1 << 20) << " MiB, above the memory cap of " << cap_bytes / (1 << 20)
      << " MiB (use a larger cell, a smaller box, or raise the cap)";
    throw InputError(s.str());
  }
}

void GridSpec::validate(const std::string& what) const {
  require(origin.allFinite(), what + ": origin must be finite");
  require(std::isfinite(cell) && cell > 0, what + ": cell must be a positive length (m)");
  require(shape[0] >= 1 && shape[1] >= 1 && shape[2] >= 1, what + ": shape must be >= 1 per axis");
}

}  // namespace freeswing
