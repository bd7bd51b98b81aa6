#include "drivers/input/joystick_config.hpp"

#include <linux/input.h>

#include <cmath>
#include <sstream>

namespace ema::drivers::input {
namespace {

template <typename T>
std::string str(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string axis_field(std::size_t k, const char* name) { return "joystick.axes[" + str(k) + "]." + name; }

}  // namespace

std::optional<ConfigError> JoystickConfig::validate() const {
  if (device.empty() || device.front() != '/')
    return ConfigError{"joystick.device", '"' + device + '"', "an absolute path"};
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const AxisConfig& a = axes[k];
    if (a.code < -1 || a.code > ABS_MAX)
      return ConfigError{axis_field(k, "code"), str(a.code), "-1 (unused) or 0.." + str(ABS_MAX) + " (ABS_*)"};
    for (std::size_t j = 0; j < k; ++j)
      if (a.code >= 0 && axes[j].code == a.code)
        return ConfigError{axis_field(k, "code"), str(a.code),
                           "a code not already used by joystick.axes[" + str(j) + "]"};
    if (!std::isfinite(a.dead_zone) || a.dead_zone < 0.0 || a.dead_zone > 0.9)
      return ConfigError{axis_field(k, "dead_zone"), str(a.dead_zone), "0..0.9"};
    if (a.min.has_value() != a.max.has_value())
      return ConfigError{axis_field(k, a.min ? "max" : "min"), "(missing)", "both min and max, or neither"};
    if (a.min && *a.min >= *a.max)
      return ConfigError{axis_field(k, "max"), str(*a.max),
                         "greater than joystick.axes[" + str(k) + "].min = " + str(*a.min)};
    if (a.center && a.min && (*a.center <= *a.min || *a.center >= *a.max))
      return ConfigError{axis_field(k, "center"), str(*a.center),
                         "strictly between min " + str(*a.min) + " and max " + str(*a.max)};
  }
  if (deadman_code < 0 || deadman_code > KEY_MAX)
    return ConfigError{"joystick.deadman_code", str(deadman_code), "0.." + str(KEY_MAX) + " (KEY_* / BTN_*)"};
  if (reset_code < -1 || reset_code > KEY_MAX)
    return ConfigError{"joystick.reset_code", str(reset_code), "-1 (none) or 0.." + str(KEY_MAX) + " (KEY_* / BTN_*)"};
  if (reset_code == deadman_code)
    return ConfigError{"joystick.reset_code", str(reset_code), "a button other than joystick.deadman_code"};
  if (silence_timeout_ns < 0 || silence_timeout_ns > 10'000'000'000)
    return ConfigError{"joystick.silence_timeout_ns", str(silence_timeout_ns), "0 (off) or up to 10000000000 (10 s)"};
  if (reopen_period_ns != 0 && (reopen_period_ns < 10'000'000 || reopen_period_ns > 60'000'000'000))
    return ConfigError{"joystick.reopen_period_ns", str(reopen_period_ns),
                       "0 (off) or 10000000 (10 ms) to 60000000000 (60 s)"};
  return std::nullopt;
}

}  // namespace ema::drivers::input
