// Fuzzes the evdev byte stream -> EventFramer -> JoystickDecoder path with arbitrary bytes, under a
// calibration also taken from the input (any calibration validate() would accept). Checked on every
// frame: every deflection is finite and within [-1, 1], unused axes read 0, and a deadman that was lost
// to SYN_DROPPED never reads held before a fresh press.
#include "drivers/input/event_decoder.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace {

using ema::drivers::input::AxisCalibration;
using ema::drivers::input::DecoderConfig;
using ema::drivers::input::EventFramer;
using ema::drivers::input::JoystickDecoder;

void require(bool ok) {
  if (!ok) std::abort();
}

std::int32_t take_i32(const std::uint8_t*& p, std::size_t& n) {
  std::int32_t v = 0;
  if (n >= sizeof v) {
    std::memcpy(&v, p, sizeof v);
    p += sizeof v;
    n -= sizeof v;
  }
  return v;
}

// A calibration from the first bytes, repaired into what configuration validation allows.
DecoderConfig config_from(const std::uint8_t*& p, std::size_t& n) {
  DecoderConfig c;
  for (std::size_t k = 0; k < c.axes.size(); ++k) {
    AxisCalibration& a = c.axes[k];
    const std::int32_t sel = take_i32(p, n);
    a.code = (sel & 0x80) ? -1 : static_cast<int>(static_cast<unsigned>(sel) % 4);  // ABS_X..ABS_RX
    std::int32_t lo = take_i32(p, n);
    std::int32_t hi = take_i32(p, n);
    if (lo > hi) std::swap(lo, hi);
    if (static_cast<std::int64_t>(hi) - lo < 2) {
      lo = -512;
      hi = 511;
    }
    a.min = lo;
    a.max = hi;
    a.center = static_cast<std::int32_t>((static_cast<std::int64_t>(lo) + hi) / 2);
    a.dead_zone = static_cast<double>(static_cast<unsigned>(sel >> 8) % 91) / 100.0;  // 0..0.9
    a.invert = (sel & 0x40) != 0;
  }
  // Distinct used codes, as validate() requires.
  for (std::size_t k = 1; k < c.axes.size(); ++k)
    for (std::size_t j = 0; j < k; ++j)
      if (c.axes[k].code >= 0 && c.axes[k].code == c.axes[j].code) c.axes[k].code = -1;
  c.deadman_code = BTN_TRIGGER;
  c.reset_code = BTN_THUMB;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const DecoderConfig cfg = config_from(data, size);
  JoystickDecoder d(cfg);
  EventFramer framer;
  bool lost = false;  // our own model: a SYN_DROPPED happened and no fresh press came since
  const auto on_event = [&](const input_event& ev) {
    if (ev.type == EV_SYN && ev.code == SYN_DROPPED) lost = true;
    if (ev.type == EV_KEY && ev.code == BTN_TRIGGER && ev.value == 1) lost = false;
    if (!d.feed(ev)) return;
    const ema::hal::JoystickState& s = d.state();
    for (std::size_t k = 0; k < s.deflection.size(); ++k) {
      require(std::isfinite(s.deflection[k]));
      require(s.deflection[k] >= -1.0 && s.deflection[k] <= 1.0);
      if (cfg.axes[k].code < 0) require(s.deflection[k] == 0.0);
    }
    if (lost) require(!s.deadman);
  };
  // Split the stream at an input-chosen point, as a pipe may.
  const std::size_t cut = size > 0 ? data[0] % (size + 1) : 0;
  framer.push(data, cut, on_event);
  framer.push(data + cut, size - cut, on_event);
  require(framer.partial_bytes() < sizeof(input_event));
  return 0;
}
