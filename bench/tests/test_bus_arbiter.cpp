// The emulated bus's arbitration: lowest identifier first when the bus falls idle, no preemption, each
// frame after its bit time (classic at 1 Mbit/s: 1 us a bit; 8 bytes 111 bits, 1 byte 55, from the field
// lengths in drivers/tests/test_bus_load_monitor.cpp), and a flood that starves the rest.
#include "bench/bus_arbiter.hpp"

#include <gtest/gtest.h>

namespace ema::bench {
namespace {

constexpr std::int64_t kUs = 1'000;

drivers::can::Frame frame(std::uint32_t id, int len) {
  drivers::can::Frame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(len);
  return f;
}

std::vector<std::uint32_t> ids(const std::vector<drivers::can::Frame>& fs) {
  std::vector<std::uint32_t> out;
  for (const auto& f : fs) out.push_back(f.id);
  return out;
}

TEST(bench_BusArbiter, AFrameIsDeliveredWhenItsTransmissionEnds) {
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  a.pass(frame(0x201, 8), 0);
  a.due(110 * kUs, out);
  EXPECT_TRUE(out.empty());
  a.due(111 * kUs, out);
  EXPECT_EQ(ids(out), (std::vector<std::uint32_t>{0x201}));
}

TEST(bench_BusArbiter, TheLowestIdentifierWinsWhenTheBusFallsIdle) {
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  a.pass(frame(0x201, 8), 0);
  a.pass(frame(0x080, 1), 0);
  a.pass(frame(0x001, 8), 0);
  // 0x001 ends at 111 us, the SYNC at 111 + 55 = 166 us, the setpoint at 166 + 111 = 277 us.
  a.due(165 * kUs, out);
  EXPECT_EQ(ids(out), (std::vector<std::uint32_t>{0x001}));
  a.due(277 * kUs, out);
  EXPECT_EQ(ids(out), (std::vector<std::uint32_t>{0x001, 0x080, 0x201}));
  EXPECT_EQ(a.counters().longest_wait_ns, 166 * kUs);
}

TEST(bench_BusArbiter, AFrameOnTheBusIsNotPreempted) {
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  a.pass(frame(0x201, 8), 0);
  a.due(50 * kUs, out);           // 0x201 won the idle bus at 0
  a.pass(frame(0x001, 8), 50 * kUs);
  a.due(300 * kUs, out);
  EXPECT_EQ(ids(out), (std::vector<std::uint32_t>{0x201, 0x001}));
}

TEST(bench_BusArbiter, AFloodOnAHigherPriorityStarvesTheSyncUntilItStops) {
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  // An 8-byte frame on 0x001 every 100 us takes 111 us of every 100: the bus never falls idle with the
  // flood's queue empty, so the SYNC offered at 0 never wins. The flood's own queue grows by 11 us a
  // frame and fills (kQueueDepth), so its sender's writes fail: refused frames.
  a.pass(frame(0x080, 1), 0);
  for (std::int64_t t = 0; t <= 20'000 * kUs; t += 100 * kUs) {
    a.pass(frame(0x001, 8), t);
    a.due(t, out);
  }
  for (const auto& f : out) EXPECT_EQ(f.id, 0x001U);
  EXPECT_GT(a.counters().dropped, 0U);
  // The flood over, its queue drains (at most kQueueDepth frames, 111 us each) and the SYNC goes.
  a.due(20'000 * kUs + (BusArbiter::kQueueDepth + 1) * 111 * kUs + 55 * kUs, out);
  EXPECT_EQ(out.back().id, 0x080U);
  EXPECT_EQ(a.waiting(), 0U);
}

TEST(bench_BusArbiter, ABabblingNodeHoldsTheBusForItsWholeWindow) {
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  a.babble(frame(0x001, 8), 1'000 * kUs, 11'000 * kUs);
  // Frames start back to back from 1 ms, 111 us each, while a start is before 11 ms: k * 111 us < 10 ms
  // for k = 0..90, 91 frames; the last ends at 1 ms + 91 x 111 us = 11.101 ms. The SYNC offered at 2 ms
  // waits for it and ends 55 us later.
  a.pass(frame(0x080, 1), 2'000 * kUs);
  a.due(11'100 * kUs, out);
  EXPECT_EQ(out.size(), 90U);
  a.due(11'101 * kUs + 54 * kUs, out);
  EXPECT_EQ(out.size(), 91U);
  a.due(11'101 * kUs + 55 * kUs, out);
  ASSERT_EQ(out.size(), 92U);
  EXPECT_EQ(out.back().id, 0x080U);
  EXPECT_EQ(a.counters().babbled, 91U);
  // Its frames are numbered in bytes 4..7.
  EXPECT_EQ(out[90].data[4], 90);
  // NMT's 0x000 would still beat it: the babbler wins only over higher identifiers.
  BusArbiter b(1e6, 5e6);
  b.babble(frame(0x001, 8), 0, 10'000 * kUs);
  b.pass(frame(0x000, 2), 0);
  std::vector<drivers::can::Frame> first;
  b.due(63 * kUs, first);  // a 2-byte frame: 47 + 16 = 63 bits
  ASSERT_EQ(first.size(), 1U);
  EXPECT_EQ(first[0].id, 0x000U);
}

TEST(bench_BusArbiter, AFullQueueRefusesTheNewestFrame) {
  BusArbiter a(1e6, 5e6);
  for (std::size_t k = 0; k <= BusArbiter::kQueueDepth; ++k) a.pass(frame(0x201, 8), 0);
  EXPECT_EQ(a.counters().dropped, 1U);
  EXPECT_EQ(a.waiting(), BusArbiter::kQueueDepth);
}

}  // namespace
}  // namespace ema::bench
