// The control loop: knows only HAL interfaces and the control library, so the same code runs against the
// simulated HAL and the board's drivers; only the wiring differs.
#pragma once

#include "control/control_stack.hpp"
#include "control/reference_shaper.hpp"
#include "control/state_estimator.hpp"
#include "firmware/supervisor.hpp"
#include "hal/clock.hpp"
#include "hal/coil_bus.hpp"
#include "hal/joystick.hpp"
#include "hal/position_source.hpp"
#include "hal/telemetry.hpp"
#include "hal/watchdog.hpp"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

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
  std::int64_t position_timeout_ns = 50'000'000;  ///< no new measurement for this long: fault in closed loop
  control::AxisVector workspace_min_m = control::AxisVector::Constant(-0.05);
  control::AxisVector workspace_max_m = control::AxisVector::Constant(0.05);
  std::int64_t joystick_timeout_ns = 100'000'000;  ///< silent joystick: hold
  double e2e_fault_count = 10.0;        ///< rejections in e2e_window_s that make a fault
  double e2e_window_s = 1.0;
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

  /// One cycle: read inputs, supervise, estimate, shape the reference, run the law, write the currents,
  /// record. Called every period from the real-time thread; must not block or allocate.
  void cycle();

  /// Asks the next cycle to shut down (safe state). Async-signal-safe: only stores an atomic flag.
  void request_shutdown() { shutdown_.store(true, std::memory_order_relaxed); }
  /// Reports that the runner saw its configured number of consecutive overruns. Thread-safe flag.
  void report_overrun_fault() { overrun_.store(true, std::memory_order_relaxed); }

  SupervisorState state() const { return supervisor_.state(); }
  std::uint32_t fault_flags() const { return supervisor_.latched_faults(); }
  const hal::TelemetryRecord& last_record() const { return record_; }
  std::uint64_t cycles() const { return cycles_; }

 private:
  std::uint32_t detect_faults(std::int64_t now, const hal::DriverReport& drivers, bool closed_loop,
                              bool estimator_unhealthy);
  const control::AxisVector& waypoint_target(double t_s);
  void command_zero(bool safe_state);

  LoopConfig cfg_;
  LoopPorts ports_;
  control::StateEstimator& estimator_;
  control::ControlStack& stack_;
  control::ReferenceShaper& shaper_;
  Supervisor supervisor_;
  std::atomic<bool> shutdown_{false};
  std::atomic<bool> overrun_{false};
  bool estimator_started_ = false;
  bool pending_non_finite_ = false;  ///< the law's output was non-finite last cycle: latch the fault
  std::int64_t last_measurement_arrival_ns_ = 0;
  bool last_position_finite_ = true;
  bool last_position_inside_ = true;
  std::uint64_t last_e2e_rejected_ = 0;
  double e2e_bucket_ = 0.0;  ///< leaky bucket of end-to-end rejections
  control::AxisVector applied_u_tpm_ = control::AxisVector::Zero();
  control::CoilVector zero_a_;
  std::size_t waypoint_index_ = 0;
  std::uint64_t cycles_ = 0;
  hal::TelemetryRecord record_;
};

}  // namespace ema::firmware
