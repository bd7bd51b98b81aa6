// The operator's joystick.
//
// Calling context: the methods below run on the loop's real-time thread, once per cycle unless their
// comment says otherwise, and never block or allocate; constructors and reset() run at start-up.
#pragma once

#include <array>
#include <cstdint>

namespace ema::hal {

/// Joystick state after calibration: deflections in [-1, 1], dead zone and inversion applied.
struct JoystickState {
  std::array<double, 3> deflection{};  ///< [1] per controlled axis, -1..1
  bool deadman = false;     ///< enabling button held
  bool reset = false;       ///< fault-reset button held
  bool connected = false;   ///< device present and delivering events
  /// [ns] on the loop's clock: when this state was last confirmed current (a live evdev device: the read
  /// itself; a periodic source: its newest report). The loop holds when it is older than the joystick
  /// timeout.
  std::int64_t timestamp_ns = 0;
};

/// A joystick device.
class Joystick {
 public:
  virtual ~Joystick() = default;
  /// The current state.
  virtual JoystickState read() = 0;
};

}  // namespace ema::hal
