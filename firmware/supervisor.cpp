#include "firmware/supervisor.hpp"

#include <cstdio>
#include <cstring>

namespace ema::firmware {

const char* to_string(SupervisorState s) {
  switch (s) {
    case SupervisorState::kBoot: return "boot";
    case SupervisorState::kWaitingForDrivers: return "waiting-for-drivers";
    case SupervisorState::kIdle: return "idle";
    case SupervisorState::kTracking: return "tracking";
    case SupervisorState::kHold: return "hold";
    case SupervisorState::kFault: return "fault";
    case SupervisorState::kShutdown: return "shutdown";
  }
  return "?";
}

hal::ControllerState controller_state(SupervisorState s) {
  switch (s) {
    case SupervisorState::kBoot:
    case SupervisorState::kWaitingForDrivers: return hal::ControllerState::kStarting;
    case SupervisorState::kIdle:
    case SupervisorState::kTracking:
    case SupervisorState::kHold: return hal::ControllerState::kOperational;
    case SupervisorState::kFault:
    case SupervisorState::kShutdown: return hal::ControllerState::kStopped;
  }
  return hal::ControllerState::kStopped;
}

const char* describe_faults(std::uint32_t bits, char* buf, unsigned size) {
  static const char* const names[] = {"non-finite-output", "driver-heartbeat", "bus",
                                      "estimator",         "driver-emergency", "position-stale",
                                      "position-non-finite", "position-outside-workspace", "e2e",
                                      "overrun", "driver-not-operational", "foreign-sender", "flood",
                                      "position-frozen"};
  buf[0] = '\0';
  for (unsigned i = 0; i < sizeof names / sizeof names[0]; ++i) {
    if (!(bits & (1u << i))) continue;
    if (buf[0]) std::strncat(buf, ",", size - std::strlen(buf) - 1);
    std::strncat(buf, names[i], size - std::strlen(buf) - 1);
  }
  if (!buf[0]) std::snprintf(buf, size, "none");
  return buf;
}

const SupervisorDecision& Supervisor::step(const SupervisorInputs& in) {
  SupervisorDecision& d = d_;
  d.start_tracking = false;
  d.reset_drivers = false;
  // A reset is an edge of the button, so a held button cannot clear a fault that comes back.
  const bool reset_edge = in.reset_request && !reset_was_down_;
  reset_was_down_ = in.reset_request;
  d.reset_pressed = reset_edge;

  if (in.shutdown_request) {
    d.state = SupervisorState::kShutdown;
  } else if (d.state != SupervisorState::kShutdown) {
    if (in.faults != 0) {
      d.latched_faults |= in.faults;
      d.state = SupervisorState::kFault;
    }
    switch (d.state) {
      case SupervisorState::kBoot:
        d.state = SupervisorState::kWaitingForDrivers;
        [[fallthrough]];
      case SupervisorState::kWaitingForDrivers:
        if (in.drivers_ready) d.state = SupervisorState::kIdle;
        break;
      case SupervisorState::kIdle:
        if (!in.drivers_ready) {
          d.state = SupervisorState::kWaitingForDrivers;
        } else if (in.deadman && in.position_valid && in.estimator_ready) {
          d.state = SupervisorState::kTracking;
          d.start_tracking = true;
        }
        break;
      case SupervisorState::kTracking:
        if (!in.deadman) d.state = SupervisorState::kHold;
        break;
      case SupervisorState::kHold:
        if (in.deadman) d.state = SupervisorState::kTracking;
        break;
      case SupervisorState::kFault:
        // Cleared only by the operator, with the deadman released and no fault present this cycle but
        // those the reset itself clears by restarting the drivers (a latched emergency, a stopped node):
        // they would otherwise hold the fault for ever. The drivers must then come back healthy before
        // idle (waiting for drivers).
        if (reset_edge && !in.deadman && (in.faults & ~kFaultsClearedByDriverRestart) == 0) {
          d.latched_faults = 0;
          d.reset_drivers = true;
          d.state = SupervisorState::kWaitingForDrivers;
        }
        break;
      case SupervisorState::kShutdown:
        break;
    }
  }
  d.closed_loop = d.state == SupervisorState::kTracking || d.state == SupervisorState::kHold;
  d.operator_moves = d.state == SupervisorState::kTracking;
  d.safe_state = d.state == SupervisorState::kFault || d.state == SupervisorState::kShutdown;
  return d;
}

}  // namespace ema::firmware
