// A hardware or software watchdog that the loop feeds.
#pragma once

namespace ema::hal {

/// Watchdog fed once per cycle; a board without one uses the default, which does nothing.
class Watchdog {
 public:
  virtual ~Watchdog() = default;
  /// Called every cycle from the real-time thread; must not block or allocate.
  virtual void kick() {}
};

}  // namespace ema::hal
