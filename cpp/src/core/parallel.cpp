#include "freeswing/core/parallel.hpp"

#include <omp.h>

#include <string>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"

namespace freeswing {

int num_threads() { return omp_get_max_threads(); }

// Above caps::kMaxThreads the request is refused: libgomp ends the process ("Thread creation
// failed", or SIGSEGV) when it cannot create a thread, e.g. 1000 threads' stacks under an
// address-space limit, so the count is bounded before OpenMP sees it.
void set_num_threads(int n) {
  if (n > caps::kMaxThreads)
    throw InputError("threads: " + std::to_string(n) + " is above the maximum of " +
                     std::to_string(caps::kMaxThreads) + " threads");
  const int all = omp_get_num_procs();
  omp_set_num_threads(n > 0 ? n : (all < caps::kMaxThreads ? all : caps::kMaxThreads));
}

}  // namespace freeswing
