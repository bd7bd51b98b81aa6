// The safety supervisor: the state machine that decides, every cycle, whether the coils may carry current.
//
//   boot -> waiting for drivers -> idle <-> tracking <-> hold
//                 any state -> fault (latched) -> [operator reset, deadman released] -> waiting for drivers
//                 any state -> shutdown (SIGINT/SIGTERM)
//
// idle and waiting command zero current every cycle (the drivers' watchdogs stay fed); fault and shutdown
// command the safe state. Every fault is detected from this cycle's inputs and the reaction (zero current)
// is commanded in the same cycle, within the 2-cycle budget.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include "hal/controller_state.hpp"

#include <cstdint>

namespace ema::firmware {

enum class SupervisorState : std::uint8_t {
  kBoot = 0,                ///< configuration validated, nothing sent yet
  kWaitingForDrivers = 1,   ///< zero current; waiting for every configured heartbeat
  kIdle = 2,                ///< disarmed: zero current every cycle
  kTracking = 3,            ///< deadman held: closed loop on the operator's reference
  kHold = 4,                ///< deadman released: the reference decelerates to a stop, the robot is held
  kFault = 5,               ///< latched: safe state until an operator reset with the deadman released
  kShutdown = 6,            ///< stopping: safe state, drivers stopped
};

const char* to_string(SupervisorState s);

/// What the drivers are told of the controller in each state: starting until the drivers are up,
/// operational while it sends setpoints it stands behind (zero when disarmed), stopped once a fault has
/// latched or the controller is shutting down.
hal::ControllerState controller_state(SupervisorState s);

/// Fault sources, as bits of TelemetryRecord::fault_flags and of the exit summary.
enum FaultBits : std::uint32_t {
  kFaultNonFiniteOutput = 1u << 0,   ///< the law produced NaN or infinity
  kFaultDriverHeartbeat = 1u << 1,   ///< a driver's heartbeat stopped
  kFaultBus = 1u << 2,               ///< bus-off or interface down
  kFaultEstimator = 1u << 3,         ///< estimator starved or diverged
  kFaultDriverEmergency = 1u << 4,   ///< a driver sent an emergency message
  kFaultPositionStale = 1u << 5,     ///< no position measurement within the timeout
  kFaultPositionNonFinite = 1u << 6, ///< NaN or infinite position
  kFaultPositionOutside = 1u << 7,   ///< position outside the workspace box
  kFaultE2e = 1u << 8,               ///< end-to-end check failures over the threshold
  kFaultOverrun = 1u << 9,           ///< consecutive loop overruns
  kFaultDriverNotOperational = 1u << 10,  ///< a live driver left NMT operational (no EMCY: it applies nothing)
  kFaultForeignSender = 1u << 11,    ///< a frame on an identifier only this controller sends: another sender
  kFaultBusLoad = 1u << 12,          ///< "flood": measured bus load at or above [can] bus_load_limit
  kFaultPositionFrozen = 1u << 13,   ///< the tracker repeated one position exactly, frame after frame
};

/// Faults that persist until the drivers are restarted, which the operator's reset does (NMT reset node):
/// present, they do not refuse the reset.
inline constexpr std::uint32_t kFaultsClearedByDriverRestart = kFaultDriverEmergency | kFaultDriverNotOperational;

/// Names of the set fault bits, comma separated, into buf. Start-up and exit only.
const char* describe_faults(std::uint32_t bits, char* buf, unsigned size);

/// What the supervisor sees each cycle (already reduced to booleans by the loop).
struct SupervisorInputs {
  bool drivers_ready = false;      ///< every configured node's heartbeat is fresh
  std::uint32_t faults = 0;        ///< fault bits detected this cycle (see FaultBits)
  bool position_valid = false;     ///< a fresh, finite position inside the workspace exists
  bool estimator_ready = false;    ///< the estimator has been started from a measurement
  bool deadman = false;            ///< deadman held and the joystick alive
  bool reset_request = false;      ///< the operator's reset button
  bool shutdown_request = false;   ///< SIGINT / SIGTERM
};

/// What the supervisor decided.
struct SupervisorDecision {
  SupervisorState state = SupervisorState::kBoot;
  bool closed_loop = false;        ///< run the law and send its currents (tracking or hold)
  bool start_tracking = false;     ///< entering tracking from idle: reference and integral start here
  bool operator_moves = false;     ///< tracking: the joystick moves the reference (false in hold)
  bool safe_state = false;         ///< command the safe state (fault, shutdown) instead of zero setpoints
  bool reset_drivers = false;      ///< ask the drivers to clear their latched faults (operator reset)
  bool reset_pressed = false;      ///< an edge of the reset button this cycle, whether it reset or not
  std::uint32_t latched_faults = 0;  ///< faults latched since the last reset
};

/// The state machine. Pure logic: no I/O, no allocation; called once per cycle from the real-time thread.
class Supervisor {
 public:
  const SupervisorDecision& step(const SupervisorInputs& in);

  SupervisorState state() const { return d_.state; }
  std::uint32_t latched_faults() const { return d_.latched_faults; }

 private:
  SupervisorDecision d_;
  bool reset_was_down_ = false;
};

}  // namespace ema::firmware
