// Configuration of the evdev joystick: which axes and buttons, calibration, dead zone, timeouts.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace ema::drivers::input {

/// A configuration value out of its allowed range, named the way the configuration file names it.
struct ConfigError {
  std::string field;  ///< e.g. "joystick.axes[1].dead_zone"
  std::string value;  ///< the offending value as written
  std::string range;  ///< what is allowed
  /// "<field> = <value>: allowed <range>"
  std::string message() const { return field + " = " + value + ": allowed " + range; }
};

/// One controlled axis (x, y, z of the workspace) and the evdev absolute axis that drives it.
struct AxisConfig {
  int code = -1;  ///< evdev ABS_* code (0..ABS_MAX); -1: the joystick does not drive this axis
  /// [counts] Raw calibration. Used when the device gives none (no EVIOCGABS, e.g. a pipe) or when
  /// JoystickConfig::use_device_calibration is false. center defaults to the middle of min..max.
  std::optional<std::int32_t> min;
  std::optional<std::int32_t> max;
  std::optional<std::int32_t> center;
  double dead_zone = 0.05;  ///< [1] fraction of each half-range around center that reads as 0 (0..0.9)
  bool invert = false;      ///< negate the deflection
};

/// An axis driven by evdev code `code`, otherwise default.
inline AxisConfig axis_on(int code) {
  AxisConfig a;
  a.code = code;
  return a;
}

struct JoystickConfig {
  std::string device = "/dev/input/event0";  ///< evdev node (a /dev/input/by-id/ path survives re-plugging)
  std::array<AxisConfig, 3> axes{axis_on(0x00), axis_on(0x01), AxisConfig{}};  ///< ABS_X, ABS_Y, unused
  int deadman_code = 0x120;  ///< EV_KEY code of the enabling button (BTN_TRIGGER)
  int reset_code = 0x121;    ///< EV_KEY code of the fault-reset button (BTN_THUMB); -1: none
  bool use_device_calibration = true;  ///< min/max (and flat) from EVIOCGABS when the device has them
  /// [ns] No event for this long reads as disconnected; 0 disables. Off by default: evdev sends nothing
  /// while nothing changes, so a stick held still with the deadman down is silent, and a timeout would drop
  /// the deadman under the operator's hand. Enable it for devices that report periodically.
  std::int64_t silence_timeout_ns = 0;
  /// [ns] After a hard loss (unplug, end of stream, read error) the device is opened again by its path this
  /// often until it is back (ReopeningJoystick); 0: the loss is latched until a restart.
  std::int64_t reopen_period_ns = 500'000'000;

  /// The first invalid value, or nothing. Start-up only.
  std::optional<ConfigError> validate() const;
};

}  // namespace ema::drivers::input
