// The fault kinds the simulated HAL injects (sim_hal/), as the soak schedules them: how each is put into a
// scenario as a window, which fault bits its detection latches, and the detection bound the docs state
// for it on the simulated HAL (docs/soak.md, "Detection bounds").
#pragma once

#include "firmware/sim/scenario.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace ema::soak {

enum class FaultKind : std::uint8_t {
  kHeartbeatStop,      ///< node 0's heartbeat stops (SimDriverFaults)
  kEmergency,          ///< node 0 sends an emergency, latched in the node until the reset
  kNotOperational,     ///< node 0 leaves NMT operational, latched in the node until the reset
  kBusOff,             ///< the bus is off
  kE2eRejections,      ///< a stream of frames failing their end-to-end check
  kPositionStop,       ///< the tracker stops sending (SimSensorConfig)
  kPositionFreeze,     ///< the tracker repeats its last position with fresh timestamps
  kPositionNonFinite,  ///< the tracker sends NaN positions
  kEstimateNonFinite,  ///< the estimate's velocity is NaN while the estimator reports itself healthy
  kJoystickDisconnect, ///< the joystick goes silent (ScriptedJoystick)
};

inline constexpr std::array<FaultKind, 10> kAllFaultKinds = {
    FaultKind::kHeartbeatStop,  FaultKind::kEmergency,         FaultKind::kNotOperational,
    FaultKind::kBusOff,         FaultKind::kE2eRejections,     FaultKind::kPositionStop,
    FaultKind::kPositionFreeze, FaultKind::kPositionNonFinite, FaultKind::kEstimateNonFinite,
    FaultKind::kJoystickDisconnect};

/// [1/s] The rate of the injected end-to-end rejections: ten times what the default leaky bucket drains.
inline constexpr double kE2eRejectionsPerS = 100.0;

const char* to_string(FaultKind k);
/// The kind to_string() names name, if any.
std::optional<FaultKind> fault_kind(const std::string& name);

/// What the loop is to do when the fault is injected.
enum class Reaction : std::uint8_t {
  kLatch,  ///< latch one of `bits` (and zero the current) within the bound
  kHold,   ///< leave tracking for hold within the bound (the joystick: not a fault)
};

struct Expectation {
  Reaction reaction = Reaction::kLatch;
  std::uint32_t bits = 0;  ///< FaultBits (firmware/supervisor.hpp), any of which is the detection
  double bound_s = 0.0;    ///< [s] from the injection to the detecting cycle, at most
};

/// What the loop is to do when k is injected, in any configuration.
Reaction reaction(FaultKind k);

/// The expected reaction to k in the configuration cfg (its loop rate, tracker, supervisor keys).
Expectation expectation(FaultKind k, const firmware::Scenario& cfg);

/// Injects k over [from_s, until_s) into cfg.sim (the windows of sim_hal/fault_window.hpp).
void inject(FaultKind k, double from_s, double until_s, firmware::Scenario& cfg);

}  // namespace ema::soak
