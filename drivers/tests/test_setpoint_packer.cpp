// One cycle's setpoint frames and SYNC.
#include "drivers/can/setpoint_packer.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace ema::drivers::can {
namespace {

CanLinkConfig coils(int n, bool fd = false) {
  CanLinkConfig c;
  c.fd = fd;
  for (int k = 0; k < n; ++k) {
    c.node_ids.push_back(static_cast<std::uint8_t>(k + 1));
    c.coils.push_back({static_cast<std::uint8_t>(k + 1), 0});
  }
  return c;
}

control::CoilVector ramp(int n) {
  control::CoilVector v(n);
  for (int k = 0; k < n; ++k) v[k] = 0.5 * (k + 1);  // 0.5 A, 1.0 A, ... = 50, 100, ... counts
  return v;
}

TEST(drivers_SetpointPacker, EightCoilsGiveTwoGroupFramesThenSync) {
  SetpointPacker p(coils(8));
  CycleFrames out;
  ASSERT_TRUE(p.pack(ramp(8), out));
  ASSERT_EQ(out.count, 3);
  EXPECT_EQ(out.frames[0].id, 0x201U);
  EXPECT_EQ(out.frames[1].id, 0x202U);
  EXPECT_EQ(out.frames[2].id, 0x080U);
}

TEST(drivers_SetpointPacker, CoilIndexSelectsGroupAndSlot) {
  // Coil index 5 (the sixth coil, 3.0 A = 300 counts) is slot 1 of group 2.
  SetpointPacker p(coils(8));
  CycleFrames out;
  ASSERT_TRUE(p.pack(ramp(8), out));
  const auto d = decode_setpoint_group(out.frames[1]);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.message.current_counts[1], 300);
}

TEST(drivers_SetpointPacker, UnusedSlotsOfTheLastGroupAreZero) {
  SetpointPacker p(coils(5));
  CycleFrames out;
  ASSERT_TRUE(p.pack(ramp(5), out));
  const auto d = decode_setpoint_group(out.frames[1]);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.message.current_counts[0], 250);
  EXPECT_EQ(d.message.current_counts[1], 0);
  EXPECT_EQ(d.message.current_counts[3], 0);
}

TEST(drivers_SetpointPacker, FramesOfACycleShareTheSyncCounterWhichThenAdvances) {
  SetpointPacker p(coils(8));
  CycleFrames out;
  p.pack(ramp(8), out);
  p.pack(ramp(8), out);
  EXPECT_EQ(decode_setpoint_group(out.frames[0]).message.counter, 1);
  EXPECT_EQ(decode_setpoint_group(out.frames[1]).message.counter, 1);
  EXPECT_EQ(decode_sync(out.frames[2]).message.counter, 1);
  EXPECT_EQ(p.next_counter(), 2);
}

TEST(drivers_SetpointPacker, FdPutsEveryCoilInOneFrame) {
  SetpointPacker p(coils(16, true));
  CycleFrames out;
  ASSERT_TRUE(p.pack(ramp(16), out));
  ASSERT_EQ(out.count, 2);
  const auto d = decode_setpoint_fd(out.frames[0]);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.message.current_counts[15], 800);  // 8.0 A
}

TEST(drivers_SetpointPacker, NonFiniteCurrentSendsNothing) {
  SetpointPacker p(coils(4));
  control::CoilVector v = ramp(4);
  v[2] = std::numeric_limits<double>::quiet_NaN();
  CycleFrames out;
  EXPECT_FALSE(p.pack(v, out));
  EXPECT_EQ(p.next_counter(), 0);
}

TEST(drivers_SetpointPacker, WrongVectorSizeSendsNothing) {
  SetpointPacker p(coils(4));
  CycleFrames out;
  EXPECT_FALSE(p.pack(ramp(3), out));
}

TEST(drivers_SetpointPacker, OverRangeCurrentIsSaturatedAndCounted) {
  SetpointPacker p(coils(4));
  control::CoilVector v = ramp(4);
  v[0] = 50.0;  // 5000 counts > 2047
  CycleFrames out;
  ASSERT_TRUE(p.pack(v, out));
  EXPECT_EQ(decode_setpoint_group(out.frames[0]).message.current_counts[0], kSetpointMaxCounts);
  EXPECT_EQ(p.clamped(), 1U);
}

TEST(drivers_SetpointPacker, SafeStateIsZeroEverywhere) {
  SetpointPacker p(coils(8));
  CycleFrames out;
  p.pack_zero(out);
  for (int i = 0; i < 2; ++i) {
    for (const std::int16_t c : decode_setpoint_group(out.frames[static_cast<std::size_t>(i)]).message.current_counts) {
      EXPECT_EQ(c, 0);
    }
  }
}

}  // namespace
}  // namespace ema::drivers::can
