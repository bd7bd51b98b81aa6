// UdpPositionSource::poll, the receiver's per-cycle path, allocates nothing: accepted, non-finite,
// corrupted and duplicate datagrams alike, and with a key the MAC check of signed, forged, unsigned, too
// old and not-allowed ones (a counting global operator new sees every heap allocation of this test
// program).
#include "drivers/udp/tests/test_key.hpp"
#include "drivers/udp/udp_position_sender.hpp"
#include "drivers/udp/udp_position_source.hpp"
#include "tests/support/counting_new.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

namespace {

using namespace ema::drivers::udp;

TEST(drivers_udp_NoAllocation, PollingEveryKindOfDatagramAllocatesNothing) {
  auto r = UdpPositionSource::create(UdpSourceOptions{});
  ASSERT_TRUE(r.source) << r.error;
  auto s = UdpPositionSender::create("127.0.0.1", r.source->port());
  ASSERT_TRUE(s.sender) << s.error;
  UdpPositionSource& source = *r.source;
  std::array<std::uint8_t, kDatagramLen> corrupted{};
  PositionDatagram d;
  d.axes = 1;
  encode(d, corrupted);
  corrupted[20] ^= 0x01;

  long allocated = 0;
  int handed_over = 0, non_finite = 0;
  for (std::uint32_t cycle = 1; cycle <= 50; ++cycle) {
    d.sequence = 2 * cycle;
    d.position_m[0] = cycle % 5 == 0 ? std::nan("") : 1e-3;
    d.quality = cycle % 7 == 0 ? std::numeric_limits<float>::quiet_NaN() : 1.0F;  // the NaN-position path
    ASSERT_TRUE(s.sender->send(d));
    ASSERT_TRUE(s.sender->send(d));  // a duplicate
    d.sequence = 2 * cycle + 1;
    ASSERT_TRUE(s.sender->send(d));  // a newer one in the same poll
    ASSERT_TRUE(s.sender->send_raw(corrupted.data(), corrupted.size()));
    for (int i = 0; i < 200 && !source.readable(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const long before = ema::testing::allocations();
    const auto m = source.poll();
    allocated += ema::testing::allocations() - before;
    if (m) ++handed_over;
    if (m && !m->position_m.allFinite()) ++non_finite;
  }
  EXPECT_EQ(allocated, 0);
  // The paths above were all taken: every cycle hands a measurement over, non-finite in cycles 5, 10, ...,
  // 50 (NaN position: 10) and 7, 14, ..., 49 (NaN quality: 7) but 35 (both): 16.
  EXPECT_EQ(handed_over, 50);
  EXPECT_EQ(non_finite, 16);
  EXPECT_GT(source.stats().rejected_duplicate, 0U);
  EXPECT_GT(source.counters().wrong_crc, 0U);
  // The counting operator new is live in this binary: one new must be seen (the test can fail).
  const long before = ema::testing::allocations();
  auto* p = new int(3);
  EXPECT_EQ(ema::testing::allocations() - before, 1);
  delete p;
}

TEST(drivers_udp_NoAllocation, PollingTheKeyedSourceAllocatesNothing) {
  const auto key = ema::drivers::udp::testing::counting_key();
  UdpSourceOptions o;
  o.key = key;
  o.allow = {"127.0.0.1"};  // the sender's address: the allow-list is searched for every datagram
  auto r = UdpPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  o.allow = {"127.0.0.2"};  // a second source that allows nobody who sends here
  auto closed = UdpPositionSource::create(o);
  ASSERT_TRUE(closed.source) << closed.error;
  auto s = UdpPositionSender::create("127.0.0.1", r.source->port(), key);
  auto forger = UdpPositionSender::create("127.0.0.1", r.source->port(), ema::drivers::udp::testing::counting_key(7));
  auto to_closed = UdpPositionSender::create("127.0.0.1", closed.source->port(), key);
  ASSERT_TRUE(s.sender && forger.sender && to_closed.sender);
  UdpPositionSource& source = *r.source;
  std::array<std::uint8_t, kDatagramLen> unsigned_v1{};

  long allocated = 0;
  int handed_over = 0;
  for (std::uint32_t cycle = 1; cycle <= 50; ++cycle) {
    PositionDatagram d;
    d.axes = 1;
    d.sequence = 2 * cycle;
    d.timestamp_ns = 10'000'000'000LL + static_cast<std::int64_t>(cycle) * 10'000'000;  // 100 Hz
    d.position_m[0] = cycle % 5 == 0 ? std::nan("") : 1e-3;
    ASSERT_TRUE(s.sender->send(d));
    ASSERT_TRUE(s.sender->send(d));       // a duplicate
    ASSERT_TRUE(forger.sender->send(d));  // a bad MAC
    encode(d, unsigned_v1);
    ASSERT_TRUE(s.sender->send_raw(unsigned_v1.data(), unsigned_v1.size()));  // unauthenticated
    PositionDatagram old = d;
    old.sequence = 2 * cycle + 1;
    old.timestamp_ns -= 2'000'000'000;  // 2 s before the newest: too old
    if (cycle > 1) {
      ASSERT_TRUE(s.sender->send(old));
    }
    ASSERT_TRUE(to_closed.sender->send(d));  // not allowed there
    for (int i = 0; i < 200 && !source.readable(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const long before = ema::testing::allocations();
    const auto m = source.poll();
    const auto none = closed.source->poll();
    allocated += ema::testing::allocations() - before;
    if (m) ++handed_over;
    EXPECT_FALSE(none);
  }
  EXPECT_EQ(allocated, 0);
  // Every path was taken: each cycle's signed datagram handed over (non-finite every fifth), and each
  // rejection counted once per cycle (too old from cycle 2 on).
  EXPECT_EQ(handed_over, 50);
  EXPECT_EQ(source.stats().rejected_duplicate, 50U);
  EXPECT_EQ(source.counters().bad_mac, 50U);
  EXPECT_EQ(source.counters().unauthenticated, 50U);
  EXPECT_EQ(source.counters().too_old, 49U);
  EXPECT_EQ(closed.source->counters().not_allowed, 50U);
}

}  // namespace
