// Time source of the loop.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include <cstdint>

namespace ema::hal {

/// Monotonic time. The board uses CLOCK_MONOTONIC; the simulation a virtual clock that it advances.
class Clock {
 public:
  virtual ~Clock() = default;
  /// [ns] Monotonic time.
  virtual std::int64_t now_ns() const = 0;
};

}  // namespace ema::hal
