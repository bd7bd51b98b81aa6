#include "firmware/joystick_setup.hpp"

#include "firmware/config.hpp"

#include <cmath>
#include <cstdio>
#include <linux/input.h>

namespace ema::firmware {
namespace {

// Default evdev codes of the controlled axes x, y, z: ABS_X, ABS_Y, ABS_Z.
constexpr std::array<int, 3> kDefaultAxisCodes{ABS_X, ABS_Y, ABS_Z};

void read_axis(Section a, drivers::input::AxisConfig& out) {
  out.code = a.integer_or("code", out.code, 0, ABS_MAX);
  if (a.has("min") || a.has("max")) {
    out.min = a.integer("min", INT32_MIN, INT32_MAX);
    out.max = a.integer("max", INT32_MIN, INT32_MAX);
  }
  if (a.has("center")) out.center = a.integer("center", INT32_MIN, INT32_MAX);
  out.dead_zone = a.number_or("dead_zone", out.dead_zone, Range::closed(0.0, 0.9));
  out.invert = a.boolean_or("invert", out.invert);
  a.finish();
}

}  // namespace

void read_joystick(std::optional<Section> s, ControllerConfig& c) {
  JoystickSetup& j = c.joystick;
  j = JoystickSetup{};
  if (!s) return;
  j.present = true;
  const std::string source = s->choice_or("source", "evdev", {"evdev", "scripted"});
  j.source = source == "evdev" ? JoystickSource::kEvdev : JoystickSource::kScripted;
  j.source_where = s->file_of("source");
  if (j.source == JoystickSource::kScripted) {
    // The script itself is the scenario's ([sim.joystick]): its reader checks that there is one.
    s->finish();
    return;
  }
  if (c.hal == HalKind::kSim)
    s->fail("source", "= \"evdev\": the simulated HAL runs in virtual time and takes its operator from "
                      "[sim.joystick]; an evdev joystick needs hal.kind = \"can\"");
  drivers::input::JoystickConfig& e = j.evdev;
  e.device = s->string_or("device", e.device);
  // One [[joystick.axes]] entry per controlled axis, in order x, y, z; by default ABS_X, ABS_Y, ABS_Z with
  // the device's own calibration.
  for (std::size_t k = 0; k < e.axes.size(); ++k) {
    e.axes[k] = drivers::input::AxisConfig{};
    e.axes[k].code = static_cast<int>(k) < c.axes ? kDefaultAxisCodes[k] : -1;
  }
  std::vector<Section> axes;
  if (s->has("axes")) {
    const auto n = static_cast<std::size_t>(c.axes);
    axes = s->tables("axes", n, n);
    for (std::size_t k = 0; k < axes.size(); ++k) read_axis(axes[k], e.axes[k]);
  }
  e.deadman_code = s->integer_or("deadman_code", e.deadman_code, 0, KEY_MAX);
  e.reset_code = s->integer_or("reset_code", e.reset_code, -1, KEY_MAX);
  e.use_device_calibration = s->boolean_or("use_device_calibration", e.use_device_calibration);
  const double silence_s = s->number_or("silence_timeout_s", 0.0, Range::closed(0.0, 10.0));
  e.silence_timeout_ns = static_cast<std::int64_t>(silence_s * 1e9);
  // 0 = off (a loss is latched until a restart), else at least 10 ms: each attempt opens a file.
  const double reopen_s = s->number_or("reopen_period_s", 0.5, Range::closed(0.0, 60.0));
  if (reopen_s != 0.0 && reopen_s < 0.01) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", reopen_s);
    s->fail("reopen_period_s", std::string("= ") + value + ": allowed 0 (never: a loss is latched) or 0.01 to 60");
  }
  e.reopen_period_ns = static_cast<std::int64_t>(std::llround(reopen_s * 1e9));
  if (auto err = e.validate()) {
    // JoystickConfig names its fields as this section does (joystick.device, joystick.axes[k].min, ...).
    // The line of the offending key: joystick.axes[k].<key> lives in the k-th [[joystick.axes]] table.
    const std::string field = err->field.rfind("joystick.", 0) == 0 ? err->field.substr(9) : err->field;
    std::string where = s->file_of(field.substr(0, field.find_first_of(".[")));
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const std::string prefix = "axes[" + std::to_string(k) + "].";
      if (field.rfind(prefix, 0) == 0) where = axes[k].file_of(field.substr(prefix.size()));
    }
    throw ConfigError(where + ": " + err->message());
  }
  s->finish();
}

}  // namespace ema::firmware
