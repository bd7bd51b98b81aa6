// Time source of the loop.
#pragma once

#include <cstdint>

namespace ema::hal {

/// Monotonic time. The board uses CLOCK_MONOTONIC; the simulation a virtual clock that it advances.
class Clock {
 public:
  virtual ~Clock() = default;
  /// [ns] Monotonic time. Called every cycle from the real-time thread; must not block or allocate.
  virtual std::int64_t now_ns() const = 0;
};

}  // namespace ema::hal
