// A hardware or software watchdog that the loop feeds.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

namespace ema::hal {

/// Watchdog fed once per cycle; a board without one uses the default, which does nothing.
class Watchdog {
 public:
  virtual ~Watchdog() = default;
  virtual void kick() {}
};

}  // namespace ema::hal
