// Fuzzes the evdev byte stream -> EventFramer -> JoystickDecoder path with arbitrary bytes, under a
// calibration also taken from the input (any calibration validate() would accept). Checked on every
// frame: every deflection is finite and within [-1, 1], unused axes read 0, and a deadman that was lost
// to SYN_DROPPED never reads held before a fresh press.
#include "drivers/input/event_decoder.hpp"
#include "drivers/input/fuzz/fuzz_input_layout.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

namespace {

using ema::drivers::input::DecoderConfig;
using ema::drivers::input::EventFramer;
using ema::drivers::input::JoystickDecoder;
using ema::drivers::input::fuzz::config_from;

void require(bool ok) {
  if (!ok) std::abort();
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
