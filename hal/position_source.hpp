// Position estimates from the imaging/tracking computer.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "control/types.hpp"

#include <cstdint>
#include <optional>

namespace ema::hal {

/// Counters of a position source; rejected inputs are counted, never fatal to the loop.
struct PositionSourceStats {
  std::uint64_t received = 0;          ///< finite measurements handed to the loop
  std::uint64_t rejected_malformed = 0;  ///< wrong size, version or field
  /// NaN or infinite position (or quality) in an otherwise well-formed report: never used for control,
  /// but handed to the loop as a non-finite measurement so that it faults in that cycle
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_duplicate = 0;  ///< sequence number already seen
  std::uint64_t rejected_reordered = 0;  ///< older sequence number than one already handed over
  /// not from the configured sender: a wrong or missing authentication tag, or a sender not allowed
  std::uint64_t rejected_unauthentic = 0;
  std::uint64_t rejected_too_old = 0;  ///< stamped too long before the newest accepted one (a replay)
};

/// A source of timestamped position measurements.
class PositionSource {
 public:
  virtual ~PositionSource() = default;

  /// The newest measurement that arrived since the previous call, if any; older ones that arrived in the
  /// same interval are dropped (the estimator wants the newest).
  virtual std::optional<control::PositionMeasurement> poll() = 0;

  /// Counters since start.
  virtual PositionSourceStats stats() const { return {}; }
};

}  // namespace ema::hal
