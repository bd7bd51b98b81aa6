// hal::TelemetrySink that hands each cycle's record to the logger thread through an SpscRing.
#pragma once

#include "firmware/rt/spsc_ring.hpp"
#include "hal/telemetry.hpp"

#include <cstddef>

namespace ema::firmware::rt {

/// Default ring size: 1024 records is about 1 s of a 1 kHz loop (about 0.5 MB for TelemetryRecord).
inline constexpr std::size_t kTelemetryRingCapacity = 1024;
using TelemetryRing = SpscRing<hal::TelemetryRecord, kTelemetryRingCapacity>;

template <std::size_t N>
class RingTelemetrySink final : public hal::TelemetrySink {
 public:
  explicit RingTelemetrySink(SpscRing<hal::TelemetryRecord, N>& ring) : ring_(ring) {}
  /// Called every cycle from the real-time thread; never blocks or allocates (a full ring drops the
  /// record and counts it in ring.dropped()).
  void record(const hal::TelemetryRecord& r) override { (void)ring_.try_push(r); }

 private:
  SpscRing<hal::TelemetryRecord, N>& ring_;
};

}  // namespace ema::firmware::rt
