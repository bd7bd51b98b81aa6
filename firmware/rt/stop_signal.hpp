// SIGINT / SIGTERM set a stop flag that the loop checks every cycle.
#pragma once

#include <atomic>

namespace ema::firmware::rt {

/// While alive, SIGINT and SIGTERM store true into flag (async-signal-safe: a lock-free atomic store) and
/// interrupt a sleeping loop (no SA_RESTART). The previous handlers come back on destruction. One
/// instance at a time per process; a second throws std::logic_error. Start-up only.
class StopSignals {
 public:
  explicit StopSignals(std::atomic<bool>& flag);
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// Number of stop signals received while installed (any thread).
  static int received();
};

}  // namespace ema::firmware::rt
