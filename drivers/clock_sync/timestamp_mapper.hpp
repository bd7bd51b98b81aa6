// Puts a position source's measurement timestamps on the loop's clock (CLOCK_MONOTONIC minus the loop's
// epoch), by one of three configured rules (docs/clock-sync.md):
//   same       the stamps are this controller's CLOCK_MONOTONIC (the emulated bench on the same host);
//   realtime   the stamps are this controller's CLOCK_REALTIME (the same host, or one whose clock is
//              disciplined with this one by PTP), mapped through the REALTIME - MONOTONIC difference read
//              at start;
//   estimated  the stamps are another computer's clock: its offset and drift are estimated online from
//              (stamp, arrival) pairs by ClockOffsetEstimator.
// Pure: no OS headers, no allocation; map() may run on the real-time thread.
#pragma once

#include "drivers/clock_sync/clock_offset_estimator.hpp"

#include <cstdint>
#include <optional>
#include <string_view>

namespace ema::drivers::clock_sync {

enum class ClockMode : std::uint8_t { kSame, kRealtime, kEstimated };

/// "same", "realtime", "estimated"; nullopt for anything else.
std::optional<ClockMode> parse_clock_mode(std::string_view word);
const char* to_string(ClockMode m);

class TimestampMapper {
 public:
  /// loop_epoch_ns: CLOCK_MONOTONIC at the loop's time 0. realtime_minus_monotonic_ns: CLOCK_REALTIME -
  /// CLOCK_MONOTONIC, read once at start (used by kRealtime only).
  TimestampMapper(ClockMode mode, std::int64_t loop_epoch_ns, std::int64_t realtime_minus_monotonic_ns,
                  const ClockSyncOptions& sync = {})
      : mode_(mode), epoch_ns_(loop_epoch_ns), realtime_minus_monotonic_ns_(realtime_minus_monotonic_ns),
        estimator_(sync) {}

  /// [ns] The loop-clock instant of a stamp that arrived at arrival_monotonic_ns (CLOCK_MONOTONIC).
  /// kEstimated feeds the pair to the estimator first. Does not block or allocate.
  std::int64_t map(std::int64_t stamp_ns, std::int64_t arrival_monotonic_ns) {
    switch (mode_) {
      case ClockMode::kSame: return stamp_ns - epoch_ns_;
      case ClockMode::kRealtime: return stamp_ns - realtime_minus_monotonic_ns_ - epoch_ns_;
      case ClockMode::kEstimated:
        last_event_ = estimator_.add(stamp_ns, arrival_monotonic_ns);
        return estimator_.to_local_ns(stamp_ns) - epoch_ns_;
    }
    return stamp_ns - epoch_ns_;
  }

  ClockMode mode() const { return mode_; }
  const ClockOffsetEstimator& estimator() const { return estimator_; }
  ClockEvent last_event() const { return last_event_; }

 private:
  ClockMode mode_;
  std::int64_t epoch_ns_;
  std::int64_t realtime_minus_monotonic_ns_;
  ClockOffsetEstimator estimator_;
  ClockEvent last_event_ = ClockEvent::kAdded;
};

}  // namespace ema::drivers::clock_sync
