// The control loop: knows only HAL interfaces and the control library, so the same code runs against the
// simulated HAL and the board's drivers; only the wiring differs.
//
// Calling context: the constructor runs at start-up (it may allocate); cycle() runs every period on the
// real-time thread and never blocks or allocates; the other methods are safe from any thread.
#pragma once

#include "control/control_stack.hpp"
#include "control/reference_shaper.hpp"
#include "control/state_estimator.hpp"
#include "firmware/fault_detector.hpp"
#include "firmware/supervisor.hpp"
#include "hal/clock.hpp"
#include "hal/coil_bus.hpp"
#include "hal/event_sink.hpp"
#include "hal/joystick.hpp"
#include "hal/position_source.hpp"
#include "hal/telemetry.hpp"
#include "hal/watchdog.hpp"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace ema::firmware {

/// Where the reference comes from.
enum class ReferenceMode : std::uint8_t { kJoystick, kWaypoints };

/// A scripted waypoint: from t_s on, the reference moves to position_m.
struct Waypoint {
  double t_s = 0.0;
  control::AxisVector position_m = control::AxisVector::Zero();
};
inline constexpr std::size_t kMaxWaypoints = 64;

struct LoopConfig {
  int axes = 1;
  std::int64_t period_ns = 1'000'000;
  ReferenceMode reference_mode = ReferenceMode::kJoystick;
  std::array<Waypoint, kMaxWaypoints> waypoints{};
  std::size_t waypoint_count = 0;
  bool estimator_faults = true;          ///< estimator starvation/divergence is a fault (not for the truth estimator)
  std::int64_t joystick_timeout_ns = 100'000'000;  ///< [ns] silent joystick: hold
  FaultDetectorConfig detection;         ///< workspace, staleness and E2E limits (axes and period as above)
};

/// The HAL objects the loop talks to; owned by the wiring of each executable.
struct LoopPorts {
  hal::Clock& clock;
  hal::PositionSource& position;
  hal::Joystick& joystick;
  hal::CoilOutput& coils;
  hal::DriverMonitor& drivers;
  hal::TelemetrySink& telemetry;
  hal::Watchdog& watchdog;
};

class ControllerLoop {
 public:
  ControllerLoop(const LoopConfig& cfg, const LoopPorts& ports, control::StateEstimator& estimator,
                 control::ControlStack& stack, control::ReferenceShaper& shaper);

  /// One cycle: read the inputs, estimate, supervise, act (the law's currents or zero), record.
  void cycle();

  /// Sends the loop's events (state changes, latched faults, operator resets) to sink from the next cycle
  /// on; nullptr sends none (the default). Start-up only, before the loop runs.
  void set_event_sink(hal::EventSink* sink) { events_ = sink; }

  /// Asks the next cycle to shut down (safe state). Async-signal-safe: only stores an atomic flag.
  void request_shutdown() { shutdown_.store(true, std::memory_order_relaxed); }
  /// Reports that the runner saw its configured number of consecutive overruns. Thread-safe flag.
  void report_overrun_fault() { overrun_.store(true, std::memory_order_relaxed); }

  SupervisorState state() const { return supervisor_.state(); }
  std::uint32_t fault_flags() const { return supervisor_.latched_faults(); }
  const hal::TelemetryRecord& last_record() const { return record_; }
  std::uint64_t cycles() const { return cycles_; }
  /// Cycles whose setpoints the coil output did not send (queue full, bus-off, interface down, error):
  /// the drivers' report carries the reason, and the drivers' watchdogs act on a lasting loss.
  std::uint64_t write_failures() const { return write_failures_; }

 private:
  /// This cycle's inputs, read once at its start.
  struct Inputs {
    std::int64_t now_ns = 0;
    hal::JoystickState joystick;
    std::optional<control::PositionMeasurement> measurement;
    const hal::DriverReport* drivers = nullptr;
  };

  Inputs read_inputs();
  void update_estimator(const Inputs& in);
  const SupervisorDecision& supervise(const Inputs& in);
  /// Runs the law and writes its currents; false when it wrote nothing (a non-finite output).
  bool act_closed_loop(const Inputs& in, const SupervisorDecision& d, const control::StateEstimate& est);
  void record(const SupervisorDecision& d, bool energized);
  /// The drivers' figures the live view shows (their temperatures).
  void record_drivers(const hal::DriverReport& r);
  const control::AxisVector& waypoint_target(double t_s);
  void command_zero(bool safe_state);
  void count_write(hal::WriteResult r) { write_failures_ += r == hal::WriteResult::kOk ? 0 : 1; }

  LoopConfig cfg_;
  LoopPorts ports_;
  hal::EventSink* events_ = nullptr;
  control::StateEstimator& estimator_;
  control::ControlStack& stack_;
  control::ReferenceShaper& shaper_;
  Supervisor supervisor_;
  FaultDetector detector_;
  std::atomic<bool> shutdown_{false};
  std::atomic<bool> overrun_{false};
  bool estimator_started_ = false;
  bool estimator_unhealthy_ = false;  ///< this cycle: starved or diverged, and such faults are enabled
  bool pending_non_finite_ = false;  ///< the law's output was non-finite last cycle: latch the fault
  std::uint64_t write_failures_ = 0;
  control::AxisVector applied_u_tpm_ = control::AxisVector::Zero();
  control::CoilVector zero_a_;
  std::size_t waypoint_index_ = 0;
  std::uint64_t cycles_ = 0;
  hal::TelemetryRecord record_;
};

}  // namespace ema::firmware
