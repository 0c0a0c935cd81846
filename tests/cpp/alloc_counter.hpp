#pragma once
// Opt-in heap-allocation counter for the whole test executable (alloc_counter.cpp replaces the
// global operator new and malloc/calloc/realloc, or under AddressSanitizer counts through its
// allocation hook). Counting happens only inside a CountAllocs scope, so the other tests linked
// into the same binary are not disturbed.
#include <atomic>

namespace freeswing::test {

extern std::atomic<bool> g_count_allocs;
extern std::atomic<long> g_allocs;

struct CountAllocs {
  CountAllocs() {
    g_allocs = 0;
    g_count_allocs = true;
  }
  ~CountAllocs() { g_count_allocs = false; }
  long count() const { return g_allocs.load(); }
};

}  // namespace freeswing::test
