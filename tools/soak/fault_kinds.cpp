#include "tools/soak/fault_kinds.hpp"

#include "firmware/supervisor.hpp"

#include <cmath>
#include <utility>

namespace ema::soak {

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::kHeartbeatStop: return "driver-heartbeat-stop";
    case FaultKind::kEmergency: return "driver-emergency";
    case FaultKind::kNotOperational: return "driver-not-operational";
    case FaultKind::kBusOff: return "bus-off";
    case FaultKind::kE2eRejections: return "e2e-rejections";
    case FaultKind::kPositionStop: return "position-stop";
    case FaultKind::kPositionFreeze: return "position-freeze";
    case FaultKind::kPositionNonFinite: return "position-non-finite";
    case FaultKind::kEstimateNonFinite: return "estimate-non-finite";
    case FaultKind::kJoystickDisconnect: return "joystick-disconnect";
  }
  return "?";
}

std::optional<FaultKind> fault_kind(const std::string& name) {
  for (const FaultKind k : kAllFaultKinds)
    if (name == to_string(k)) return k;
  return std::nullopt;
}

namespace {

/// [s] The E2E leaky bucket's detection: the n-th rejection arrives n / r after the injection; by then
/// the bucket holds at least n - L (n / r + 2 periods) (it drains L = count / window per second, and from
/// one cycle before the first rejection), which first exceeds the fault count at the smallest such n; the
/// next cycle sees it. README.md, "Supervisor and faults": more than e2e_fault_count within e2e_window_s.
double e2e_bound_s(const firmware::Scenario& cfg) {
  const double count = cfg.supervisor.e2e_fault_count;
  const double leak_per_s = count / cfg.supervisor.e2e_window_s;
  const double period_s = cfg.period_s();
  const double n = std::floor((count + 2.0 * leak_per_s * period_s) / (1.0 - leak_per_s / kE2eRejectionsPerS)) + 1.0;
  return n / kE2eRejectionsPerS + period_s;
}

}  // namespace

Reaction reaction(FaultKind k) {
  if (k == FaultKind::kJoystickDisconnect) return Reaction::kHold;
  return Reaction::kLatch;
}

Expectation expectation(FaultKind k, const firmware::Scenario& cfg) {
  using namespace firmware;
  const double period_s = cfg.period_s();
  const double frame_s = 1.0 / cfg.sim.sensor.rate_hz;
  const double latency_s = cfg.sim.sensor.latency_s;
  switch (k) {
    // The simulated drivers report at once: the first cycle at or after the injection sees it.
    case FaultKind::kHeartbeatStop: return {Reaction::kLatch, kFaultDriverHeartbeat, period_s};
    case FaultKind::kEmergency: return {Reaction::kLatch, kFaultDriverEmergency, period_s};
    case FaultKind::kNotOperational: return {Reaction::kLatch, kFaultDriverNotOperational, period_s};
    case FaultKind::kBusOff: return {Reaction::kLatch, kFaultBus, period_s};
    case FaultKind::kE2eRejections: return {Reaction::kLatch, kFaultE2e, e2e_bound_s(cfg)};
    // The last frame captured before the injection reaches the loop within latency + a period; the
    // position is stale position_timeout_s after that arrival (the estimator may starve first).
    case FaultKind::kPositionStop:
      return {Reaction::kLatch, kFaultPositionStale | kFaultEstimator,
              latency_s + cfg.supervisor.position_timeout_s + 2.0 * period_s};
    // The first NaN frame is captured within a frame period, arrives latency later, is polled within a
    // period.
    case FaultKind::kPositionNonFinite:
      return {Reaction::kLatch, kFaultPositionNonFinite, frame_s + latency_s + period_s};
    // The law's output is NaN in the first cycle at or after the injection (zero current then), latched
    // in the next.
    case FaultKind::kEstimateNonFinite: return {Reaction::kLatch, kFaultNonFiniteOutput, 2.0 * period_s};
    // README.md: a scripted joystick silent for joystick_timeout_s is a hold (this one says so at once).
    case FaultKind::kJoystickDisconnect:
      return {Reaction::kHold, 0u, cfg.supervisor.joystick_timeout_s + period_s};
    // The first frame captured at or after the injection (within a frame period) is the frozen one; each
    // of the next position_frozen_frames repeats it exactly, and the last of them arrives latency later and
    // is read within a period, in the cycle that latches. A robot moving fast enough makes the estimator
    // gate the frozen frames as outliers first (5 in a row: diverged), which stops the coils sooner.
    case FaultKind::kPositionFreeze:
      return {Reaction::kLatch, kFaultPositionFrozen | kFaultEstimator,
              (cfg.supervisor.position_frozen_frames + 1) * frame_s + latency_s + period_s};
  }
  return {};
}

void inject(FaultKind k, double from_s, double until_s, firmware::Scenario& cfg) {
  firmware::SimulationConfig& m = cfg.sim;
  sim::SimDriverFaults& d = m.faults;
  sim::SimSensorConfig& t = m.sensor;
  // The window's two ends in the simulated HAL's configuration.
  const auto ends = [&]() -> std::pair<double*, double*> {
    switch (k) {
      case FaultKind::kHeartbeatStop: return {&d.heartbeat_stop_after_s, &d.heartbeat_stop_until_s};
      case FaultKind::kEmergency: return {&d.emergency_after_s, &d.emergency_until_s};
      case FaultKind::kNotOperational: return {&d.not_operational_after_s, &d.not_operational_until_s};
      case FaultKind::kBusOff: return {&d.bus_off_after_s, &d.bus_off_until_s};
      case FaultKind::kE2eRejections: return {&d.e2e_rejections_after_s, &d.e2e_rejections_until_s};
      case FaultKind::kPositionStop: return {&t.stop_after_s, &t.stop_until_s};
      case FaultKind::kPositionFreeze: return {&t.freeze_after_s, &t.freeze_until_s};
      case FaultKind::kPositionNonFinite: return {&t.non_finite_after_s, &t.non_finite_until_s};
      case FaultKind::kEstimateNonFinite: return {&m.estimate_non_finite_after_s, &m.estimate_non_finite_until_s};
      case FaultKind::kJoystickDisconnect: return {&m.joystick_disconnect_after_s, &m.joystick_disconnect_until_s};
    }
    return {nullptr, nullptr};
  }();
  if (!ends.first) return;
  *ends.first = from_s;
  *ends.second = until_s;
  if (k == FaultKind::kE2eRejections) d.e2e_rejections_per_s = kE2eRejectionsPerS;
}

}  // namespace ema::soak
