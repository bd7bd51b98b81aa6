// This host's clocks, as the position sources read them: CLOCK_MONOTONIC (the loop's), CLOCK_REALTIME
// (the kernel's receive stamps, and the tracker's clock in the `realtime` clock mode), and the difference
// between the two. The one part of drivers/clock_sync/ that reads the operating system (header only; the
// library itself stays pure).
#pragma once

#include <cstdint>
#include <ctime>
#include <limits>

namespace ema::drivers::clock_sync {

/// [ns] CLOCK_MONOTONIC now.
inline std::int64_t monotonic_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// [ns] CLOCK_REALTIME now.
inline std::int64_t realtime_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// [ns] CLOCK_REALTIME - CLOCK_MONOTONIC now: the realtime reading against the mean of two monotonic
/// readings around it, the tightest pair of three tries. Read back to back, a preemption between the two
/// reads would count as part of the difference (seen at up to 4 ms inside User-Mode Linux, where each
/// read is a trapped system call); bracketed, the error is at most half the tightest pair's span.
inline std::int64_t realtime_minus_monotonic_ns() {
  std::int64_t best = 0, best_span = std::numeric_limits<std::int64_t>::max();
  for (int i = 0; i < 3; ++i) {
    const std::int64_t m0 = monotonic_now_ns();
    const std::int64_t rt = realtime_now_ns();
    const std::int64_t m1 = monotonic_now_ns();
    if (m1 - m0 < best_span) {
      best_span = m1 - m0;
      best = rt - (m0 + (m1 - m0) / 2);
    }
  }
  return best;
}

}  // namespace ema::drivers::clock_sync
