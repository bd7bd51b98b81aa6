#include "drivers/input/event_decoder.hpp"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>

namespace ema::drivers::input {
namespace {

input_event ev(std::uint16_t type, std::uint16_t code, std::int32_t value, long sec = 0, long usec = 0) {
  input_event e{};
  e.input_event_sec = sec;
  e.input_event_usec = usec;
  e.type = type;
  e.code = code;
  e.value = value;
  return e;
}

AxisCalibration ten_bit(double dead_zone = 0.0, bool invert = false) {
  // A 10-bit stick: 0..1023, center 512, so the half-ranges are 512 below and 511 above.
  AxisCalibration c;
  c.code = ABS_X;
  c.min = 0;
  c.max = 1023;
  c.center = 512;
  c.dead_zone = dead_zone;
  c.invert = invert;
  return c;
}

DecoderConfig two_axes() {
  DecoderConfig c;
  c.axes[0] = ten_bit();
  c.axes[1] = ten_bit();
  c.axes[1].code = ABS_Y;
  return c;
}

TEST(input_Normalise, CenterAndEndsMapToZeroAndPlusMinusOne) {
  const AxisCalibration c = ten_bit();
  EXPECT_DOUBLE_EQ(normalise(c, 512), 0.0);
  EXPECT_DOUBLE_EQ(normalise(c, 1023), 1.0);
  EXPECT_DOUBLE_EQ(normalise(c, 0), -1.0);
  // Each side by its own half-range: 768 is 256 of 511 above, 256 is 256 of 512 below.
  EXPECT_DOUBLE_EQ(normalise(c, 768), 256.0 / 511.0);
  EXPECT_DOUBLE_EQ(normalise(c, 256), -0.5);
}

TEST(input_Normalise, AnOffCenterStickStillReachesBothEnds) {
  // Center 200 of 0..1000: 0 -> -1 (200 below), 1000 -> +1 (800 above), 600 -> +0.5.
  AxisCalibration c = ten_bit();
  c.max = 1000;
  c.center = 200;
  EXPECT_DOUBLE_EQ(normalise(c, 0), -1.0);
  EXPECT_DOUBLE_EQ(normalise(c, 1000), 1.0);
  EXPECT_DOUBLE_EQ(normalise(c, 600), 0.5);
}

TEST(input_Normalise, TheDeadZoneReadsZeroAndTheRestIsRescaledWithoutAJump) {
  // Dead zone 0.1: |x| <= 0.1 -> 0; beyond, (|x| - 0.1) / 0.9, so x = 0.55 -> 0.5 and x = 1 -> 1.
  const AxisCalibration c = ten_bit(0.1);
  EXPECT_DOUBLE_EQ(normalise(c, 512 + 51), 0.0);   // 51/511 = 0.0998 inside
  EXPECT_DOUBLE_EQ(normalise(c, 512 - 51), 0.0);   // 51/512 inside
  EXPECT_NEAR(normalise(c, 256), -(0.5 - 0.1) / 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(normalise(c, 1023), 1.0);
  // Continuity at the edge: just outside the zone is just above 0.
  EXPECT_LT(normalise(c, 512 + 52), 0.002);
}

TEST(input_Normalise, InversionNegates) {
  EXPECT_DOUBLE_EQ(normalise(ten_bit(0.0, true), 1023), -1.0);
  EXPECT_DOUBLE_EQ(normalise(ten_bit(0.0, true), 256), 0.5);
}

TEST(input_Normalise, ValuesBeyondTheCalibratedRangeAreClampedAndUnusedAxesReadZero) {
  const AxisCalibration c = ten_bit();
  EXPECT_DOUBLE_EQ(normalise(c, 5000), 1.0);
  EXPECT_DOUBLE_EQ(normalise(c, std::numeric_limits<std::int32_t>::min()), -1.0);
  AxisCalibration unused;
  EXPECT_DOUBLE_EQ(normalise(unused, 700), 0.0);
}

TEST(input_Decoder, ChangesTakeEffectTogetherAtSynReport) {
  JoystickDecoder d(two_axes());
  EXPECT_FALSE(d.feed(ev(EV_ABS, ABS_X, 1023)));
  EXPECT_FALSE(d.feed(ev(EV_KEY, BTN_TRIGGER, 1)));
  EXPECT_DOUBLE_EQ(d.state().deflection[0], 0.0);  // not yet: the frame is open
  EXPECT_FALSE(d.state().deadman);
  EXPECT_TRUE(d.feed(ev(EV_SYN, SYN_REPORT, 0, 12, 500)));
  EXPECT_DOUBLE_EQ(d.state().deflection[0], 1.0);
  EXPECT_TRUE(d.state().deadman);
  EXPECT_EQ(d.state().timestamp_ns, 12'000'500'000);
  EXPECT_EQ(d.frames(), 1u);
}

TEST(input_Decoder, ButtonsPressRepeatAndRelease) {
  JoystickDecoder d(two_axes());
  d.feed(ev(EV_KEY, BTN_TRIGGER, 1));
  d.feed(ev(EV_KEY, BTN_THUMB, 1));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_TRUE(d.state().deadman);
  EXPECT_TRUE(d.state().reset);
  d.feed(ev(EV_KEY, BTN_TRIGGER, 2));  // auto-repeat: still held
  d.feed(ev(EV_KEY, BTN_THUMB, 0));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_TRUE(d.state().deadman);
  EXPECT_FALSE(d.state().reset);
  d.feed(ev(EV_KEY, BTN_TRIGGER, 0));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_FALSE(d.state().deadman);
}

TEST(input_Decoder, OtherCodesAndTypesAreIgnored) {
  JoystickDecoder d(two_axes());
  d.feed(ev(EV_ABS, ABS_RZ, 1023));
  d.feed(ev(EV_KEY, BTN_BASE, 1));
  d.feed(ev(EV_MSC, MSC_SCAN, 4));
  d.feed(ev(EV_REL, REL_X, 3));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_DOUBLE_EQ(d.state().deflection[0], 0.0);
  EXPECT_DOUBLE_EQ(d.state().deflection[1], 0.0);
  EXPECT_DOUBLE_EQ(d.state().deflection[2], 0.0);
  EXPECT_FALSE(d.state().deadman);
}

TEST(input_Decoder, AfterSynDroppedTheFrameIsDiscardedAndTheDeadmanReadsReleasedUntilPressedAgain) {
  // The deadman was held; the kernel's buffer overflowed (SYN_DROPPED), so a release may have been lost.
  // The rest of that frame is discarded; later frames apply, but the deadman reads released until a
  // fresh press (value 1) or a resync from the device; an auto-repeat (2) is not a fresh press.
  JoystickDecoder d(two_axes());
  d.feed(ev(EV_KEY, BTN_TRIGGER, 1));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  ASSERT_TRUE(d.state().deadman);
  d.feed(ev(EV_SYN, SYN_DROPPED, 0));
  d.feed(ev(EV_ABS, ABS_X, 1023));  // part of the broken frame
  EXPECT_FALSE(d.feed(ev(EV_SYN, SYN_REPORT, 0)));
  EXPECT_TRUE(d.needs_resync());
  d.feed(ev(EV_ABS, ABS_Y, 0));
  d.feed(ev(EV_KEY, BTN_TRIGGER, 2));
  EXPECT_TRUE(d.feed(ev(EV_SYN, SYN_REPORT, 0)));
  EXPECT_DOUBLE_EQ(d.state().deflection[0], 0.0);   // the dropped frame's X never applied
  EXPECT_DOUBLE_EQ(d.state().deflection[1], -1.0);  // the next frame did
  EXPECT_FALSE(d.state().deadman);
  d.feed(ev(EV_KEY, BTN_TRIGGER, 1));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_TRUE(d.state().deadman);
  EXPECT_EQ(d.drops(), 1u);
}

TEST(input_Decoder, ResyncInstallsTheDevicesState) {
  JoystickDecoder d(two_axes());
  d.feed(ev(EV_SYN, SYN_DROPPED, 0));
  d.resync(true, false, {1023, 512, 0});
  EXPECT_FALSE(d.needs_resync());
  EXPECT_TRUE(d.state().deadman);
  EXPECT_DOUBLE_EQ(d.state().deflection[0], 1.0);
}

TEST(input_Decoder, DeadmanHeldWhenTheDeviceIsOpenedReadsReleasedUntilReleasedAndPressedAgain) {
  // start() with the deadman held (through boot, stuck, taped down): the other inputs apply, the deadman
  // does not, neither while still held (an auto-repeat is not a press) nor after its release; the press
  // after the release does.
  JoystickDecoder d(two_axes());
  d.start(true, false, {1023, 512, 0});
  EXPECT_TRUE(d.deadman_held_at_start());
  EXPECT_FALSE(d.state().deadman);
  EXPECT_DOUBLE_EQ(d.state().deflection[0], 1.0);
  d.feed(ev(EV_KEY, BTN_TRIGGER, 2));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_FALSE(d.state().deadman);
  d.feed(ev(EV_KEY, BTN_TRIGGER, 0));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_FALSE(d.state().deadman);
  d.feed(ev(EV_KEY, BTN_TRIGGER, 1));
  d.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_TRUE(d.state().deadman);
  // Released at open: nothing to wait for.
  JoystickDecoder r(two_axes());
  r.start(false, false, {512, 512, 0});
  EXPECT_FALSE(r.deadman_held_at_start());
  r.feed(ev(EV_KEY, BTN_TRIGGER, 1));
  r.feed(ev(EV_SYN, SYN_REPORT, 0));
  EXPECT_TRUE(r.state().deadman);
}

TEST(input_EventTime, SaturatesInsteadOfOverflowing) {
  EXPECT_EQ(event_time_ns(ev(EV_SYN, 0, 0, 3, 250)), 3'000'250'000);
#if LONG_MAX > INT32_MAX
  EXPECT_EQ(event_time_ns(ev(EV_SYN, 0, 0, std::numeric_limits<long>::max(), 0)),
            std::numeric_limits<std::int64_t>::max());
  // Found by fuzz_input_events: seconds that fit alone, overflowing once the microseconds are added
  // (9223372035 s = 9223372035000000000 ns, 1807 ms short of INT64_MAX; 16711680 us is 16.7 s more).
  EXPECT_EQ(event_time_ns(ev(EV_SYN, 0, 0, 9'223'372'035L, 16'711'680L)), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(event_time_ns(ev(EV_SYN, 0, 0, -9'223'372'036L, -1'000'000L)), std::numeric_limits<std::int64_t>::min());
#else
  // A 32-bit time_t (Debian 12 armhf): the extremes of the fields fit in 64-bit nanoseconds, so they come
  // out exact, not saturated: 2147483647 s and 2147483647 us are 2147483647000000000 + 2147483647000 ns,
  // below INT64_MAX (about 9.22e18); -2147483648 s and us likewise above INT64_MIN.
  constexpr std::int64_t kMax = std::numeric_limits<long>::max(), kMin = std::numeric_limits<long>::min();
  EXPECT_EQ(event_time_ns(ev(EV_SYN, 0, 0, LONG_MAX, LONG_MAX)), kMax * 1'000'000'000 + kMax * 1'000);
  EXPECT_EQ(event_time_ns(ev(EV_SYN, 0, 0, LONG_MIN, LONG_MIN)), kMin * 1'000'000'000 + kMin * 1'000);
#endif
}

TEST(input_EventFramer, ReassemblesRecordsSplitAcrossReads) {
  input_event in[2] = {ev(EV_ABS, ABS_X, 77), ev(EV_SYN, SYN_REPORT, 0)};
  const auto* bytes = reinterpret_cast<const unsigned char*>(in);
  EventFramer f;
  int got = 0;
  std::int32_t first_value = 0;
  const auto on = [&](const input_event& e) {
    if (got++ == 0) first_value = e.value;
  };
  f.push(bytes, 5, on);
  EXPECT_EQ(got, 0);
  EXPECT_EQ(f.partial_bytes(), 5u);
  f.push(bytes + 5, sizeof in - 5 - 1, on);
  EXPECT_EQ(got, 1);
  f.push(bytes + sizeof in - 1, 1, on);
  EXPECT_EQ(got, 2);
  EXPECT_EQ(first_value, 77);
  EXPECT_EQ(f.partial_bytes(), 0u);
}

}  // namespace
}  // namespace ema::drivers::input
