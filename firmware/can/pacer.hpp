// Minimal absolute-time pacing of a periodic loop on CLOCK_MONOTONIC (clock_nanosleep, TIMER_ABSTIME).
// Kept alone so that the full real-time runner (SCHED_FIFO, latency histograms) can replace it.
#pragma once

#include <cstdint>

namespace ema::firmware::can {

/// [ns] CLOCK_MONOTONIC now.
std::int64_t monotonic_ns();

class Pacer {
 public:
  Pacer(std::int64_t start_ns, std::int64_t period_ns) : next_ns_(start_ns), period_ns_(period_ns) {}

  /// Sleeps until the next period boundary. A cycle that ends past its boundary does not sleep; when the
  /// loop fell more than one period behind it skips the missed boundaries (counted as slips) instead of
  /// running a burst of catch-up cycles.
  void wait_next();

  std::uint64_t overruns() const { return overruns_; }  ///< cycles that ended past their boundary
  std::uint64_t slips() const { return slips_; }        ///< boundaries skipped

 private:
  std::int64_t next_ns_;
  std::int64_t period_ns_;
  std::uint64_t overruns_ = 0;
  std::uint64_t slips_ = 0;
};

}  // namespace ema::firmware::can
