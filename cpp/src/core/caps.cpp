#include "freeswing/core/caps.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "freeswing/core/error.hpp"

namespace freeswing::caps {

namespace {
std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

// cgroup v2 (memory.max) or v1 (memory.limit_in_bytes) limit of this process, or +inf.
double cgroup_limit() {
  for (const char* p : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream f(p);
    std::string s;
    if (f >> s && s != "max") {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (end && *end == '\0' && v > 0) return v;
    }
  }
  return INFINITY;
}
}  // namespace

void check_count(double count, double cap, const std::string& field, const std::string& what) {
  if (!(count <= cap))  // also NaN
    throw InputError(field + ": " + what + " would be " + num(count) + ", above the cap of " + num(cap));
}

double physical_memory_bytes() {
  const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES));
  const double page = static_cast<double>(sysconf(_SC_PAGE_SIZE));
  const double ram = pages > 0 && page > 0 ? pages * page : INFINITY;
  return std::min(ram, cgroup_limit());
}

double memory_budget(double requested, const std::string& field) {
  require(std::isfinite(requested) && requested > 0, field + ": must be a positive number of bytes");
  const double phys = physical_memory_bytes();
  if (requested > phys)
    throw InputError(field + ": " + num(requested / (1 << 20)) + " MiB is more than this machine's " +
                     num(phys / (1 << 20)) + " MiB of physical memory");
  return requested;
}

double default_memory_budget() { return std::min(2.0 * (1 << 30), 0.5 * physical_memory_bytes()); }

}  // namespace freeswing::caps
