// The evdev fuzzer's committed seeds (drivers/input/fuzz/corpus/, written by make_corpus.py from the
// kernel's event codes with Python's struct) decode through the product's framer and decoder into the
// joystick session each one describes, so the corpus cannot rot silently when the layout changes.
#include "drivers/input/event_decoder.hpp"
#include "drivers/input/fuzz/fuzz_input_layout.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace ema::drivers::input {
namespace {

struct Outcome {
  std::uint64_t frames;  ///< SYN_REPORTs that completed a frame
  bool deadman;
  bool reset;
  std::array<double, 3> deflection;
};

// The seeds hold 24-byte records, struct input_event of a 64-bit host (int64 seconds, int64 microseconds,
// uint16 type, uint16 code, int32 value, little endian); a 32-bit board's is 16 bytes. Each record is
// re-packed into this build's input_event, so the framer and the decoder see the stream a device would give
// them here, on the host (where this is a copy) and on the board alike.
constexpr std::size_t kSeedEventBytes = 24;

std::vector<std::uint8_t> native_events(const std::uint8_t* p, std::size_t n, const std::string& name) {
  EXPECT_EQ(n % kSeedEventBytes, 0U) << name << ": the stream ends inside an event";
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + kSeedEventBytes <= n; i += kSeedEventBytes) {
    std::int64_t sec = 0, usec = 0;
    std::uint16_t type = 0, code = 0;
    std::int32_t value = 0;
    std::memcpy(&sec, p + i, 8);
    std::memcpy(&usec, p + i + 8, 8);
    std::memcpy(&type, p + i + 16, 2);
    std::memcpy(&code, p + i + 18, 2);
    std::memcpy(&value, p + i + 20, 4);
    input_event ev{};
    ev.input_event_sec = static_cast<decltype(ev.input_event_sec)>(sec);
    ev.input_event_usec = static_cast<decltype(ev.input_event_usec)>(usec);
    ev.type = type;
    ev.code = code;
    ev.value = value;
    const auto* b = reinterpret_cast<const std::uint8_t*>(&ev);
    out.insert(out.end(), b, b + sizeof ev);
  }
  return out;
}

Outcome decode_seed(const std::string& name) {
  std::ifstream f(std::string(EMA_INPUT_CORPUS_DIR) + "/" + name, std::ios::binary);
  EXPECT_TRUE(f) << name;
  const std::vector<std::uint8_t> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_GT(raw.size(), fuzz::kCalibrationLen) << name;
  const std::uint8_t* p = raw.data();
  std::size_t n = raw.size();
  JoystickDecoder d(fuzz::config_from(p, n));
  EXPECT_EQ(n, raw.size() - fuzz::kCalibrationLen) << name;
  const std::vector<std::uint8_t> events = native_events(p, n, name);
  EventFramer framer;
  framer.push(events.data(), events.size(), [&](const input_event& ev) { d.feed(ev); });
  EXPECT_EQ(framer.partial_bytes(), 0U) << name << ": the stream ends inside an event";
  return {d.frames(), d.state().deadman, d.state().reset, d.state().deflection};
}

// Axes -512..511 (center (-512 + 511) / 2 = 0 in integer division), dead zone 0.05. Five SYN_REPORTs;
// the last frame releases the deadman with X at -512: -512 / 512 = -1, the dead zone rescaled away.
TEST(input_FuzzCorpus, PressAndMoveEndsReleasedAtFullNegativeX) {
  const Outcome o = decode_seed("press_and_move");
  EXPECT_EQ(o.frames, 5U);
  EXPECT_FALSE(o.deadman);
  EXPECT_DOUBLE_EQ(o.deflection[0], -1.0);
  EXPECT_DOUBLE_EQ(o.deflection[1], 0.0);
  EXPECT_DOUBLE_EQ(o.deflection[2], 0.0);
}

// Four SYN_REPORTs, the one ending the dropped frame completes none: 3 frames. X = 400 was in the dropped
// frame; X = 200 with dead zone 0.1 reads (200 / 511 - 0.1) / 0.9; the fresh press holds the deadman.
TEST(input_FuzzCorpus, DroppedWhileHeldKeepsOnlyCompleteFrames) {
  const Outcome o = decode_seed("dropped_while_held");
  EXPECT_EQ(o.frames, 3U);
  EXPECT_TRUE(o.deadman);
  EXPECT_NEAR(o.deflection[0], (200.0 / 511.0 - 0.1) / 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(o.deflection[2], 0.0);  // unused axis
}

TEST(input_FuzzCorpus, ResetButtonPressedAndReleased) {
  const Outcome o = decode_seed("reset_button");
  EXPECT_EQ(o.frames, 2U);
  EXPECT_FALSE(o.reset);
  EXPECT_FALSE(o.deadman);
}

// ABS_RX over 0..1023 (center 1023 / 2 = 511), inverted, no dead zone: it ends at 511, the center.
TEST(input_FuzzCorpus, ThrottleInvertedEndsCentred) {
  const Outcome o = decode_seed("throttle_inverted");
  EXPECT_EQ(o.frames, 3U);
  EXPECT_TRUE(o.deadman);
  EXPECT_DOUBLE_EQ(o.deflection[0], 0.0);
}

}  // namespace
}  // namespace ema::drivers::input
