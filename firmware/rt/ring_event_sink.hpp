// hal::EventSink that hands each event to the event log's writer thread through an SpscRing, stamped with
// the wall clock (docs/event-log.md).
#pragma once

#include "firmware/rt/spsc_ring.hpp"
#include "hal/event_sink.hpp"

#include <time.h>

#include <cstddef>
#include <cstdint>

namespace ema::firmware::rt {

/// 256 events: the loop makes a handful per state change, so a full ring means the writer has stalled.
inline constexpr std::size_t kEventRingCapacity = 256;
using EventRing = SpscRing<hal::EventRecord, kEventRingCapacity>;

class RingEventSink final : public hal::EventSink {
 public:
  explicit RingEventSink(EventRing& ring) : ring_(ring) {}
  /// Called from the real-time thread; never blocks or allocates: clock_gettime is the vDSO's, and a full
  /// ring drops the event and counts it in ring.dropped().
  void record(const hal::EventRecord& e) override {
    hal::EventRecord stamped = e;
    timespec ts{};
    ::clock_gettime(CLOCK_REALTIME, &ts);
    stamped.utc_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    stamped.sequence = ++offered_;  // a gap the writer sees is a drop, placed where it happened
    (void)ring_.try_push(stamped);
  }

 private:
  EventRing& ring_;
  std::uint64_t offered_ = 0;  ///< loop thread only
};

}  // namespace ema::firmware::rt
