// A scenario on the simulated HAL paced in real time (ema-controller --realtime), so that it can be
// watched live: the fixed-rate runner of the board steps the session once per loop period, and the
// logger thread, never the loop, writes the log and publishes the telemetry stream (docs/telemetry.md).
#pragma once

#include "firmware/csv_log.hpp"
#include "firmware/run_summary.hpp"
#include "firmware/sim/scenario.hpp"
#include "firmware/sim/sim_session.hpp"
#include "hal/event_sink.hpp"

#include <atomic>
#include <cstdint>
#include <string>

namespace ema::firmware {

/// What a paced run reports beyond the summary: the loop's timing and the telemetry counters, as lines.
struct PacedRunReport {
  RunSummary summary;
  std::string timing;     ///< rt::format_summary: cycles, overruns, wake-up and compute percentiles
  std::string telemetry;  ///< TelemetryPublisher::summary_line, empty when [telemetry] enabled = false
  std::uint64_t rows_dropped = 0;  ///< cycles the full ring kept from the logger thread (CSV and stream)
};

/// Runs cfg for sim.duration_s of wall time on the fixed-rate runner ([runtime] applies: priority, memory
/// lock, CPU), log (optional) written by the logger thread. SIGINT/SIGTERM (stop) end it at a cycle
/// boundary with the safe state. on_loop_cycle, when given, sees every cycle on the loop thread after its
/// record was handed to the logger (for tests: it must not block or allocate). events, when given, receives
/// the loop's events on the loop thread (docs/event-log.md). Throws std::runtime_error naming what could
/// not be set up.
PacedRunReport run_paced(const Scenario& cfg, CsvLog* log, const std::atomic<bool>& stop,
                         const SimCycleObserver& on_loop_cycle = {}, hal::EventSink* events = nullptr);

}  // namespace ema::firmware
