// hal::Clock on CLOCK_MONOTONIC: the board's time source, the same clock the runner schedules on.
#pragma once

#include "firmware/rt/fixed_rate_runner.hpp"
#include "hal/clock.hpp"

namespace ema::firmware::rt {

/// Optionally relative to an epoch on the same clock (a run's start), so that loop time starts at 0.
class MonotonicClock final : public hal::Clock {
 public:
  explicit MonotonicClock(std::int64_t epoch_ns = 0) : epoch_ns_(epoch_ns) {}
  /// [ns] CLOCK_MONOTONIC less the epoch (a vDSO call: no system call, never blocks or allocates).
  std::int64_t now_ns() const override { return monotonic_now_ns() - epoch_ns_; }

 private:
  std::int64_t epoch_ns_;
};

}  // namespace ema::firmware::rt
