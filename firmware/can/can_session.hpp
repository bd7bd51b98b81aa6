// Wiring of the loop to the board's drivers: CLOCK_MONOTONIC, the UDP position source, the joystick of
// [joystick] (the evdev device, or a scripted operator on a test bench), CanCoilBus, and telemetry
// through a lock-free ring to a logger thread (summary and CSV), paced by the fixed-rate runner. The loop code is the same as in simulation; only this wiring differs.
#pragma once

#include "firmware/config/config.hpp"
#include "firmware/run_summary.hpp"
#include "hal/clock.hpp"
#include "hal/event_sink.hpp"
#include "hal/joystick.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace ema::firmware::can {

/// Builds the scripted operator (joystick.source = "scripted", a bench test without a person at the stick)
/// on the run's clock. The script is the scenario's, so the executable that reads it supplies this.
using ScriptedOperator = std::function<std::unique_ptr<hal::Joystick>(const hal::Clock&)>;

struct CanRunOptions {
  std::optional<std::string> log_path;  ///< CSV, one row per cycle (no plant truth: those columns are empty)
  std::optional<std::string> summary_json_path;  ///< the summary and its verdict as JSON
  ScriptedOperator scripted_operator;   ///< required when joystick.source = "scripted"
  hal::EventSink* events = nullptr;     ///< the loop's events (docs/event-log.md); none when null
  std::optional<RunSummary>* summary_out = nullptr;  ///< when given, receives the summary of a run that started
};

/// Runs cfg (hal.kind = "can") until SIGINT/SIGTERM or [can] run_duration_s; the loop's supervisor waits
/// for the drivers and the position (zero current meanwhile). At the end one shutdown cycle commands the
/// safe state (zero current, NMT stop), the log is flushed and the summary printed with its verdict.
/// Returns the process exit status: the verdict's (firmware/run_summary.hpp exit_status(): 0 tracked,
/// 4 authority lost, 5 faulted, 6 never armed, 7 unstable tuning, 8 interrupted by SIGINT/SIGTERM), or 1
/// when the run could not start: the link or the position socket cannot be opened, or a driver did not
/// answer within [can] driver_wait_s. A run that could not start leaves no log file behind.
int run_on_can(const ControllerConfig& cfg, const CanRunOptions& options);

}  // namespace ema::firmware::can
