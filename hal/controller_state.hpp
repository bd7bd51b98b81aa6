// What the controller says of itself to the drivers: hal::CoilOutput::report_state() (over CAN, the state
// byte of its heartbeat). Alone in its header so that the supervisor's state names need nothing else.
#pragma once

#include <cstdint>

namespace ema::hal {

enum class ControllerState : std::uint8_t {
  kStarting,     ///< configuration loaded, the drivers being started: zero current
  kOperational,  ///< sending setpoints every cycle (zero while disarmed)
  kStopped,      ///< latched fault or shutdown: the drivers told to stop, zero current until a reset
};

}  // namespace ema::hal
