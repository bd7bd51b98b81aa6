// The control loop: knows only HAL interfaces and the control library, so the same code runs against the
// simulated HAL and the board's drivers; only the wiring differs.
#pragma once

#include "control/control_stack.hpp"
#include "control/reference_shaper.hpp"
#include "control/state_estimator.hpp"
#include "hal/clock.hpp"
#include "hal/coil_bus.hpp"
#include "hal/joystick.hpp"
#include "hal/position_source.hpp"
#include "hal/telemetry.hpp"
#include "hal/watchdog.hpp"

#include <array>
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

/// State of the loop as the operator sees it.
enum class LoopState : std::uint8_t {
  kWaitingForPosition = 0,  ///< no position yet: zero current
  kRunning = 1,             ///< closed loop; the deadman gates the reference's motion
  kFault = 2,               ///< latched: zero current every cycle
};

/// Fault sources, as bits of TelemetryRecord::fault_flags.
enum FaultBits : std::uint32_t {
  kFaultNonFiniteOutput = 1u << 0,  ///< the law produced NaN or infinity
  kFaultDriver = 1u << 1,           ///< a driver lost its heartbeat or sent an emergency
  kFaultBus = 1u << 2,              ///< bus-off or interface down
  kFaultEstimator = 1u << 3,        ///< estimator starved or diverged
};

struct LoopConfig {
  int axes = 1;
  std::int64_t period_ns = 1'000'000;
  ReferenceMode reference_mode = ReferenceMode::kJoystick;
  std::array<Waypoint, kMaxWaypoints> waypoints{};
  std::size_t waypoint_count = 0;
  bool fault_on_estimator_starvation = true;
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

  /// One cycle: read inputs, estimate, shape the reference, run the law, write the currents, record.
  /// Called every period from the real-time thread; must not block or allocate.
  void cycle();

  /// Commands zero current (shutdown or an external fault). Must not block or allocate.
  void enter_safe_state();

  LoopState state() const { return state_; }
  std::uint32_t fault_flags() const { return fault_flags_; }
  const control::ControlCycle& last_cycle() const { return stack_.step_result(); }
  const hal::TelemetryRecord& last_record() const { return record_; }
  std::uint64_t cycles() const { return cycles_; }

 private:
  void latch_fault(std::uint32_t bits);
  const control::AxisVector& waypoint_target(double t_s);

  LoopConfig cfg_;
  LoopPorts ports_;
  control::StateEstimator& estimator_;
  control::ControlStack& stack_;
  control::ReferenceShaper& shaper_;
  LoopState state_ = LoopState::kWaitingForPosition;
  std::uint32_t fault_flags_ = 0;
  control::AxisVector applied_u_tpm_ = control::AxisVector::Zero();
  std::size_t waypoint_index_ = 0;
  std::uint64_t cycles_ = 0;
  hal::TelemetryRecord record_;
};

}  // namespace ema::firmware
