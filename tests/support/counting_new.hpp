// A counting replacement of the global operator new, for tests and benchmarks that prove a code path
// allocates nothing. Include it in exactly one translation unit of the executable; read
// ema::testing::allocations() before and after the path under test. Eigen's own heap path is caught
// separately by EIGEN_RUNTIME_NO_MALLOC (Eigen::internal::set_is_malloc_allowed(false)).
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace ema::testing {
inline std::atomic<long> g_allocations{0};
inline thread_local long t_allocations = 0;
/// Number of global operator new calls so far in this process.
inline long allocations() { return g_allocations.load(std::memory_order_relaxed); }
/// Number of global operator new calls so far on the calling thread (other threads of the process, such
/// as a driver's worker, do not count).
inline long thread_allocations() { return t_allocations; }
}  // namespace ema::testing

// The replacement pair is malloc/free on both sides; GCC's -Wmismatched-new-delete cannot see that the
// global operator new below is the one that produced the pointer.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ema::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++ema::testing::t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
