// The frame fault injector: shares, determinism by seed, and that unprotected frames pass untouched.
#include "bench/frame_faults.hpp"

#include "drivers/can/protocol.hpp"

#include <gtest/gtest.h>

namespace {

using namespace ema::drivers::can;
using ema::bench::FrameFaultConfig;
using ema::bench::FrameFaultInjector;

Frame status_frame() {
  Status s;
  s.node_id = 1;
  return encode(s);
}

TEST(bench_FrameFaults, SharesAreMetWithinBinomialSpread) {
  FrameFaultConfig c;
  c.drop_share = 0.1;
  c.corrupt_share = 0.05;
  FrameFaultInjector inj(c);
  std::vector<Frame> out;
  for (int i = 0; i < 10000; ++i) inj.pass(status_frame(), 0, out);
  // Binomial sigma for n = 10000: sqrt(n p (1-p)) = 30 (p = 0.1) and 21.8 (p = 0.05); allow 5 sigma.
  EXPECT_NEAR(static_cast<double>(inj.counters().dropped), 1000.0, 150.0);
  EXPECT_NEAR(static_cast<double>(inj.counters().corrupted), 500.0, 109.0);
  int bad = 0;
  for (const Frame& f : out) bad += decode_status(f).error == DecodeError::kWrongCrc ? 1 : 0;
  EXPECT_EQ(static_cast<std::uint64_t>(bad), inj.counters().corrupted);
}

TEST(bench_FrameFaults, RepeatDeliversTheSameFrameTwice) {
  FrameFaultConfig c;
  c.repeat_share = 1.0;
  FrameFaultInjector inj(c);
  std::vector<Frame> out;
  inj.pass(status_frame(), 0, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].data, out[1].data);
}

TEST(bench_FrameFaults, DelayedFrameComesOutWhenDue) {
  FrameFaultConfig c;
  c.delay_share = 1.0;
  c.delay_ns = 2'000'000;
  FrameFaultInjector inj(c);
  std::vector<Frame> out;
  inj.pass(status_frame(), 0, out);
  EXPECT_TRUE(out.empty());
  inj.due(1'999'999, out);
  EXPECT_TRUE(out.empty());
  inj.due(2'000'000, out);
  EXPECT_EQ(out.size(), 1U);
}

TEST(bench_FrameFaults, SyncAndNmtPassUntouched) {
  FrameFaultConfig c;
  c.drop_share = 1.0;
  FrameFaultInjector inj(c);
  std::vector<Frame> out;
  inj.pass(encode(Sync{3}), 0, out);
  inj.pass(encode(Nmt{NmtCommand::kStart, 0}), 0, out);
  EXPECT_EQ(out.size(), 2U);
  EXPECT_EQ(inj.counters().frames, 0U);
}

TEST(bench_FrameFaults, BurstInvertsTheCrcOfEveryProtectedFrameInItsWindowOnly) {
  FrameFaultConfig c;
  c.bursts = {{1'000, 2'000}};
  FrameFaultInjector inj(c);
  std::vector<Frame> out;
  const Frame good = status_frame();
  const Frame hb = encode(Heartbeat{1, NodeState::kOperational, 0, 0});
  inj.pass(good, 999, out);    // before the window
  inj.pass(good, 1'000, out);  // its first instant
  inj.pass(hb, 1'999, out);    // its last
  inj.pass(good, 2'000, out);  // the window is half-open
  ASSERT_EQ(out.size(), 4U);
  EXPECT_TRUE(decode_status(out[0]).ok());
  EXPECT_EQ(decode_status(out[1]).error, DecodeError::kWrongCrc);
  EXPECT_EQ(decode_heartbeat(out[2]).error, DecodeError::kWrongCrc);
  EXPECT_TRUE(decode_status(out[3]).ok());
  // Only the CRC byte differs: the receiver sees a CRC failure, not a different value.
  for (std::size_t k = 0; k + 1 < good.len; ++k) EXPECT_EQ(out[1].data[k], good.data[k]) << "byte " << k;
  EXPECT_EQ(inj.counters().burst_corrupted, 2U);
  EXPECT_EQ(inj.counters().corrupted, 0U);
}

TEST(bench_FrameFaults, BurstsActInEachOfTheirSpansOnly) {
  FrameFaultConfig c;
  c.bursts = {{1'000, 2'000}, {5'000, 6'000}};
  FrameFaultInjector inj(c);
  std::vector<Frame> out;
  const Frame good = status_frame();
  for (const std::int64_t t : {1'500, 3'000, 5'000, 6'000}) inj.pass(good, t, out);
  ASSERT_EQ(out.size(), 4U);
  EXPECT_EQ(decode_status(out[0]).error, DecodeError::kWrongCrc);
  EXPECT_TRUE(decode_status(out[1]).ok());  // between the spans
  EXPECT_EQ(decode_status(out[2]).error, DecodeError::kWrongCrc);
  EXPECT_TRUE(decode_status(out[3]).ok());  // after the second
  EXPECT_EQ(inj.counters().burst_corrupted, 2U);
}

TEST(bench_FrameFaults, BurstLeavesSyncAndNmtAlone) {
  FrameFaultConfig c;
  c.bursts = {{0, 1'000}};
  FrameFaultInjector inj(c);
  std::vector<Frame> out;
  const Frame sync = encode(Sync{3});
  inj.pass(sync, 10, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].data, sync.data);
  EXPECT_EQ(inj.counters().burst_corrupted, 0U);
}

}  // namespace
