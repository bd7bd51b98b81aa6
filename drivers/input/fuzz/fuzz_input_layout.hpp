// The byte layout of the evdev fuzzer's input (fuzz_input_events.cpp), shared with the test that checks
// the committed seeds (drivers/input/tests/test_fuzz_corpus.cpp) and written by make_corpus.py;
// docs/fuzzing.md describes it. The input is a calibration of the three axes (3 x 3 little-endian int32:
// selector, min, max; 36 bytes), then a stream of struct input_event records (24 bytes each on a 64-bit
// host: tv_sec, tv_usec, type, code, value), which the harness splits in two at an input-chosen byte.
#pragma once

#include "drivers/input/event_decoder.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

namespace ema::drivers::input::fuzz {

inline constexpr std::size_t kCalibrationLen = 36;  ///< [bytes] 3 axes x (selector, min, max)

inline std::int32_t take_i32(const std::uint8_t*& p, std::size_t& n) {
  std::int32_t v = 0;
  if (n >= sizeof v) {
    std::memcpy(&v, p, sizeof v);
    p += sizeof v;
    n -= sizeof v;
  }
  return v;
}

// A calibration from the first bytes, repaired into what configuration validation allows. A selector's
// bit 7 leaves the axis unused, else its low bits pick ABS_X..ABS_RX; bits 8.. give the dead zone (0..0.9
// in steps of 0.01), bit 6 inverts. min > max are swapped; a range narrower than 2 counts is -512..511.
inline DecoderConfig config_from(const std::uint8_t*& p, std::size_t& n) {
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

}  // namespace ema::drivers::input::fuzz
