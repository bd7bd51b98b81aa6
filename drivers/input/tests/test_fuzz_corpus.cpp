// The evdev fuzzer's committed seeds (drivers/input/fuzz/corpus/, written by make_corpus.py from the
// kernel's event codes with Python's struct) decode through the product's framer and decoder into the
// joystick session each one describes, so the corpus cannot rot silently when the layout changes.
#include "drivers/input/event_decoder.hpp"
#include "drivers/input/fuzz/fuzz_input_layout.hpp"

#include <gtest/gtest.h>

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

// The seeds hold 24-byte records, struct input_event of a 64-bit host; a 32-bit board's is 16 bytes.
class input_FuzzCorpus : public ::testing::Test {
 protected:
  void SetUp() override {
    if (sizeof(input_event) != 24) GTEST_SKIP() << "the seeds' events are a 64-bit host's (24 bytes)";
  }
};

Outcome decode_seed(const std::string& name) {
  std::ifstream f(std::string(EMA_INPUT_CORPUS_DIR) + "/" + name, std::ios::binary);
  EXPECT_TRUE(f) << name;
  const std::vector<std::uint8_t> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_GT(raw.size(), fuzz::kCalibrationLen) << name;
  const std::uint8_t* p = raw.data();
  std::size_t n = raw.size();
  JoystickDecoder d(fuzz::config_from(p, n));
  EXPECT_EQ(n, raw.size() - fuzz::kCalibrationLen) << name;
  EventFramer framer;
  framer.push(p, n, [&](const input_event& ev) { d.feed(ev); });
  EXPECT_EQ(framer.partial_bytes(), 0U) << name << ": the stream ends inside an event";
  return {d.frames(), d.state().deadman, d.state().reset, d.state().deflection};
}

// Axes -512..511 (center (-512 + 511) / 2 = 0 in integer division), dead zone 0.05. Five SYN_REPORTs;
// the last frame releases the deadman with X at -512: -512 / 512 = -1, the dead zone rescaled away.
TEST_F(input_FuzzCorpus, PressAndMoveEndsReleasedAtFullNegativeX) {
  const Outcome o = decode_seed("press_and_move");
  EXPECT_EQ(o.frames, 5U);
  EXPECT_FALSE(o.deadman);
  EXPECT_DOUBLE_EQ(o.deflection[0], -1.0);
  EXPECT_DOUBLE_EQ(o.deflection[1], 0.0);
  EXPECT_DOUBLE_EQ(o.deflection[2], 0.0);
}

// Four SYN_REPORTs, the one ending the dropped frame completes none: 3 frames. X = 400 was in the dropped
// frame; X = 200 with dead zone 0.1 reads (200 / 511 - 0.1) / 0.9; the fresh press holds the deadman.
TEST_F(input_FuzzCorpus, DroppedWhileHeldKeepsOnlyCompleteFrames) {
  const Outcome o = decode_seed("dropped_while_held");
  EXPECT_EQ(o.frames, 3U);
  EXPECT_TRUE(o.deadman);
  EXPECT_NEAR(o.deflection[0], (200.0 / 511.0 - 0.1) / 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(o.deflection[2], 0.0);  // unused axis
}

TEST_F(input_FuzzCorpus, ResetButtonPressedAndReleased) {
  const Outcome o = decode_seed("reset_button");
  EXPECT_EQ(o.frames, 2U);
  EXPECT_FALSE(o.reset);
  EXPECT_FALSE(o.deadman);
}

// ABS_RX over 0..1023 (center 1023 / 2 = 511), inverted, no dead zone: it ends at 511, the center.
TEST_F(input_FuzzCorpus, ThrottleInvertedEndsCentred) {
  const Outcome o = decode_seed("throttle_inverted");
  EXPECT_EQ(o.frames, 3U);
  EXPECT_TRUE(o.deadman);
  EXPECT_DOUBLE_EQ(o.deflection[0], 0.0);
}

}  // namespace
}  // namespace ema::drivers::input
