#include "firmware/config/joystick_setup.hpp"

#include "firmware/config/config.hpp"
#include "firmware/config/settings.hpp"

#include <cmath>
#include <cstdio>
#include <linux/input.h>

namespace ema::firmware {
namespace {

namespace joystick = settings::joystick;
namespace joystick_axes = settings::joystick_axes;
static_assert(settings::kEvdevKeyMax == KEY_MAX && settings::kEvdevAbsMax == ABS_MAX,
              "the settings table's evdev code ranges are <linux/input.h>'s");

// Default evdev codes of the controlled axes x, y, z: ABS_X, ABS_Y, ABS_Z.
constexpr std::array<int, 3> kDefaultAxisCodes{ABS_X, ABS_Y, ABS_Z};

void read_axis(Section a, drivers::input::AxisConfig& out) {
  out.code = a.integer_or(joystick_axes::code, out.code);
  if (a.has(joystick_axes::min) || a.has(joystick_axes::max)) {
    out.min = a.integer(joystick_axes::min);
    out.max = a.integer(joystick_axes::max);
  }
  if (a.has(joystick_axes::center)) out.center = a.integer(joystick_axes::center);
  out.dead_zone = a.number(joystick_axes::dead_zone);
  out.invert = a.boolean(joystick_axes::invert);
  a.finish();
}

}  // namespace

void read_joystick(std::optional<Section> s, ControllerConfig& c) {
  JoystickSetup& j = c.joystick;
  j = JoystickSetup{};
  if (!s) return;
  j.present = true;
  const std::string source = s->choice(joystick::source);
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
  e.device = s->text(joystick::device);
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
  e.deadman_code = s->integer(joystick::deadman_code);
  e.reset_code = s->integer(joystick::reset_code);
  e.use_device_calibration = s->boolean(joystick::use_device_calibration);
  const double silence_s = s->number(joystick::silence_timeout_s);
  e.silence_timeout_ns = static_cast<std::int64_t>(silence_s * 1e9);
  // 0 = off (a loss is latched until a restart), else at least 10 ms: each attempt opens a file.
  const double reopen_s = s->number(joystick::reopen_period_s);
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
