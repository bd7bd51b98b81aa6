// UdpPositionSource::poll, the receiver's per-cycle path, allocates nothing: accepted, non-finite,
// corrupted and duplicate datagrams alike (a counting global operator new sees every heap allocation of
// this test program).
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

}  // namespace
