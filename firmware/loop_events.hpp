// The loop's events (hal/event_sink.hpp) from what one cycle's supervision saw: every fault bit that
// latched with the figures that tripped it, every edge of the reset button and whether it reset, and the
// state change. The figures of each kind are documented in docs/event-log.md.
//
// Calling context: report_cycle_events() runs on the real-time thread inside ControllerLoop::cycle(); it
// fills records on the stack and hands them to the sink: no blocking, no allocation.
#pragma once

#include "firmware/fault_detector.hpp"
#include "firmware/supervisor.hpp"
#include "hal/coil_bus.hpp"
#include "hal/event_sink.hpp"
#include "hal/telemetry.hpp"

#include <cstdint>

namespace ema::firmware {

/// What one cycle's supervision saw and decided.
struct SupervisedCycle {
  std::int64_t now_ns = 0;                  ///< [ns] loop time of the cycle
  SupervisorState before = SupervisorState::kBoot;
  std::uint32_t latched_before = 0;         ///< fault bits latched before the cycle
  const SupervisorInputs* inputs = nullptr;
  const SupervisorDecision* decision = nullptr;
  const hal::DriverReport* drivers = nullptr;
  const FaultDetector* detector = nullptr;
  const hal::TelemetryRecord* record = nullptr;  ///< this cycle's estimator figures
};

/// The fault event of one latched bit, with the figures the cycle has for it.
hal::EventRecord fault_event(std::uint32_t bit, const SupervisedCycle& c);

/// Hands the cycle's events to sink, in causal order: latched faults, the reset, the state change.
void report_cycle_events(hal::EventSink& sink, const SupervisedCycle& c);

}  // namespace ema::firmware
