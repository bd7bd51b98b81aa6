// Events leaving the loop: supervisor state changes, latched faults and operator resets, as they happen
// (docs/event-log.md). The per-cycle stream is hal/telemetry.hpp; this one carries only what changed.
//
// Calling context: EventSink::record() runs on the loop's real-time thread and never blocks or allocates.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace ema::hal {

/// What happened (the event log's kind column, docs/event-log.md).
enum class EventKind : std::uint8_t {
  kState = 1,  ///< the supervisor changed state
  kFault = 2,  ///< a fault bit latched (one event per bit)
  kReset = 3,  ///< an edge of the operator's reset button, accepted or refused
};

/// Why an operator reset was refused (EventRecord::code of a kReset event).
enum class ResetRefusal : std::uint8_t {
  kAccepted = 0,
  kNotInFault = 1,    ///< nothing latched: the reset has nothing to clear
  kDeadmanHeld = 2,   ///< a reset needs the deadman released
  kFaultPresent = 3,  ///< a fault is present in this cycle (EventRecord::fault_bits)
  kShuttingDown = 4,  ///< the controller is shutting down
};

/// One event, fixed size, copied through a lock-free ring. The figures' meaning depends on the kind and,
/// for a fault, on the bit (docs/event-log.md); NaN is "none".
struct EventRecord {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

  std::int64_t t_ns = 0;         ///< [ns] loop time of the cycle it happened in
  std::int64_t utc_ns = 0;       ///< [ns] CLOCK_REALTIME when it was recorded (set by the sink)
  std::uint64_t sequence = 0;    ///< 1, 2, ... per sink, dropped events included (set by the sink)
  EventKind kind = EventKind::kState;
  std::uint8_t state = 0;        ///< supervisor state after the cycle (SupervisorState)
  std::uint8_t prev_state = 0;   ///< supervisor state before the cycle
  std::uint32_t fault_bits = 0;  ///< kFault: the bit that latched; kReset: the faults present this cycle
  std::int32_t node = -1;        ///< the driver node concerned; -1 none
  std::int64_t code = 0;         ///< an integer figure (kReset: ResetRefusal; a fault's: docs/event-log.md)
  std::array<double, 3> figure{kNone, kNone, kNone};  ///< real figures, units per kind
};

/// Where the loop's events go (a ring to the event log's writer thread). Optional port of the loop.
class EventSink {
 public:
  virtual ~EventSink() = default;
  /// Called from the real-time thread in the cycle the event happened; must not block or allocate (a
  /// full queue drops the event and counts it).
  virtual void record(const EventRecord& e) = 0;
};

}  // namespace ema::hal
