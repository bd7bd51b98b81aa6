// hal::Clock on CLOCK_MONOTONIC: the board's time source, the same clock the runner schedules on.
#pragma once

#include "firmware/rt/fixed_rate_runner.hpp"
#include "hal/clock.hpp"

namespace ema::firmware::rt {

class MonotonicClock final : public hal::Clock {
 public:
  /// [ns] CLOCK_MONOTONIC (a vDSO call: no system call, never blocks or allocates).
  std::int64_t now_ns() const override { return monotonic_now_ns(); }
};

}  // namespace ema::firmware::rt
