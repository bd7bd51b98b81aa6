// The monitor's session and sequence bookkeeping: losses, restarts and stale datagrams.
#include "tools/monitor/stream_receiver.hpp"

#include <gtest/gtest.h>

using ema::monitor::SessionChange;
using ema::monitor::StreamCounters;
using ema::monitor::StreamTracker;

namespace {
ema::drivers::telemetry::Header h(std::uint32_t session, std::uint32_t seq) { return {{}, session, seq, 0}; }
}  // namespace

TEST(StreamTracker, CountsTheDatagramsMissingBetweenSequenceNumbers) {
  StreamTracker t;
  StreamCounters c;
  bool stale = false;
  EXPECT_EQ(t.on_header(h(5, 10), c, stale), SessionChange::kFirst);
  EXPECT_EQ(t.on_header(h(5, 11), c, stale), SessionChange::kSame);
  EXPECT_EQ(t.on_header(h(5, 15), c, stale), SessionChange::kSame);  // 12, 13, 14 lost
  EXPECT_EQ(c.lost, 3U);
  EXPECT_EQ(c.sessions, 1U);
}

TEST(StreamTracker, ANewSessionIsARestartNotALoss) {
  StreamTracker t;
  StreamCounters c;
  bool stale = false;
  t.on_header(h(5, 1000), c, stale);
  EXPECT_EQ(t.on_header(h(6, 0), c, stale), SessionChange::kRestarted);
  EXPECT_EQ(c.lost, 0U);
  EXPECT_EQ(c.sessions, 2U);
}

TEST(StreamTracker, AnOlderOrRepeatedDatagramIsStale) {
  StreamTracker t;
  StreamCounters c;
  bool stale = false;
  t.on_header(h(5, 10), c, stale);
  t.on_header(h(5, 11), c, stale);
  t.on_header(h(5, 11), c, stale);
  EXPECT_TRUE(stale);
  t.on_header(h(5, 9), c, stale);
  EXPECT_TRUE(stale);
  EXPECT_EQ(c.stale, 2U);
  EXPECT_EQ(c.lost, 0U);
}

TEST(StreamTracker, TheSequenceWrapsWithoutALoss) {
  StreamTracker t;
  StreamCounters c;
  bool stale = false;
  t.on_header(h(5, 0xFFFFFFFFU), c, stale);
  t.on_header(h(5, 0), c, stale);
  EXPECT_FALSE(stale);
  EXPECT_EQ(c.lost, 0U);
}
