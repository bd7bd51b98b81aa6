// The emulated bus: the controller's frames in the order it queued them, each after its bit time (classic
// at 1 Mbit/s: 1 us a bit; 8 bytes 111 bits, 1 byte 55, 2 bytes 63, from the field lengths in
// drivers/tests/test_bus_load_monitor.cpp), no preemption, and a babbling node that wins every
// arbitration against a higher identifier.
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

TEST(bench_BusArbiter, TheSendersFramesKeepTheirOrderTheSyncAfterItsSetpoints) {
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  a.pass(frame(0x201, 8), 0);
  a.pass(frame(0x080, 1), 0);
  // The setpoint ends at 111 us, the SYNC (a lower identifier, but queued after it) at 166 us.
  a.due(165 * kUs, out);
  EXPECT_EQ(ids(out), (std::vector<std::uint32_t>{0x201}));
  a.due(166 * kUs, out);
  EXPECT_EQ(ids(out), (std::vector<std::uint32_t>{0x201, 0x080}));
  EXPECT_EQ(a.counters().longest_wait_ns, 111 * kUs);
}

TEST(bench_BusArbiter, ABabblingNodeHoldsTheBusForItsWholeWindow) {
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  a.babble(frame(0x001, 8), 1'000 * kUs, 11'000 * kUs);
  // Its frames start back to back from 1 ms, 111 us each, while a start is before 11 ms: k * 111 us <
  // 10 ms for k = 0..90, 91 frames; the last ends at 1 ms + 91 x 111 us = 11.101 ms. The SYNC queued at
  // 2 ms waits for it and ends 55 us later.
  a.pass(frame(0x080, 1), 2'000 * kUs);
  a.due(11'100 * kUs, out);
  EXPECT_EQ(out.size(), 90U);
  a.due(11'101 * kUs + 54 * kUs, out);
  EXPECT_EQ(out.size(), 91U);
  a.due(11'101 * kUs + 55 * kUs, out);
  ASSERT_EQ(out.size(), 92U);
  EXPECT_EQ(out.back().id, 0x080U);
  EXPECT_EQ(a.counters().babbled, 91U);
  EXPECT_EQ(out[90].data[4], 90);  // its frames are numbered in bytes 4..7
}

TEST(bench_BusArbiter, AFrameOnTheBusIsNotPreemptedByTheBabbler) {
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  a.pass(frame(0x201, 8), 0);
  a.babble(frame(0x001, 8), 50 * kUs, 1'000 * kUs);
  a.due(222 * kUs, out);  // the setpoint won the idle bus at 0; the babbler's first frame ends at 222 us
  EXPECT_EQ(ids(out), (std::vector<std::uint32_t>{0x201, 0x001}));
}

TEST(bench_BusArbiter, OnlyAnNmtFrameAtTheHeadOfTheQueueBeatsTheBabbler) {
  // NMT's 0x000 wins over 0x001 when it is the frame the sender offers; behind a setpoint it waits too.
  BusArbiter a(1e6, 5e6);
  std::vector<drivers::can::Frame> out;
  a.babble(frame(0x001, 8), 0, 10'000 * kUs);
  a.pass(frame(0x000, 2), 0);
  a.due(63 * kUs, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].id, 0x000U);
  BusArbiter b(1e6, 5e6);
  std::vector<drivers::can::Frame> stuck;
  b.babble(frame(0x001, 8), 0, 10'000 * kUs);
  b.pass(frame(0x201, 8), 0);
  b.pass(frame(0x000, 2), 0);
  b.due(9'000 * kUs, stuck);
  for (const auto& f : stuck) EXPECT_EQ(f.id, 0x001U);
  EXPECT_EQ(b.waiting(), 2U);
}

TEST(bench_BusArbiter, AFullQueueRefusesTheNewestFrame) {
  BusArbiter a(1e6, 5e6);
  for (std::size_t k = 0; k <= BusArbiter::kQueueDepth; ++k) a.pass(frame(0x201, 8), 0);
  EXPECT_EQ(a.counters().dropped, 1U);
  EXPECT_EQ(a.waiting(), BusArbiter::kQueueDepth);
}

}  // namespace
}  // namespace ema::bench
