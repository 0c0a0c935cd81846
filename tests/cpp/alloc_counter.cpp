#include "alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace freeswing::test {
std::atomic<bool> g_count_allocs{false};
std::atomic<long> g_allocs{0};
}  // namespace freeswing::test

using freeswing::test::g_allocs;
using freeswing::test::g_count_allocs;

static inline void note() {
  if (g_count_allocs.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FREESWING_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FREESWING_ASAN 1
#endif

#ifdef FREESWING_ASAN
// AddressSanitizer owns malloc and operator new (replacing them would hand it blocks it did not
// allocate); it calls a hook on every allocation instead, which counts the same events.
// (declared here: GCC ships no sanitizer/allocator_interface.h; libasan exports the function)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, std::size_t) { note(); }
void on_free(const volatile void*) {}
const int hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace

#else
// glibc's own allocator entry points: the replacements below forward to them.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

// malloc family: catches Eigen's dynamic allocations and C code.
extern "C" void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}

// operator new: counted here too (it is not guaranteed to go through malloc).
void* operator new(std::size_t n) {
  note();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  note();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif
