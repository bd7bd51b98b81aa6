// The receiver and the sender on 127.0.0.1: acceptance, ordering rules and counters.
#include "drivers/udp/udp_position_sender.hpp"
#include "drivers/udp/udp_position_source.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

namespace {

using namespace ema::drivers::udp;

class drivers_udp_Loopback : public ::testing::Test {
 protected:
  void SetUp() override {
    UdpSourceOptions o;
    o.axes = 1;
    o.tracker_to_loop_offset_ns = 1'000;
    auto r = UdpPositionSource::create(o);
    ASSERT_TRUE(r.source) << r.error;
    source_ = std::move(r.source);
    auto s = UdpPositionSender::create("127.0.0.1", source_->port());
    ASSERT_TRUE(s.sender) << s.error;
    sender_ = std::move(s.sender);
  }

  // Stamped 5000 ns + seq unless a stamp is given.
  void send(std::uint32_t seq, double x = 1e-3, std::int64_t stamp_ns = -1) {
    PositionDatagram d;
    d.axes = 1;
    d.sequence = seq;
    d.timestamp_ns = stamp_ns >= 0 ? stamp_ns : 5'000 + seq;
    d.position_m[0] = x;
    ASSERT_TRUE(sender_->send(d));
  }

  // Loopback delivery is immediate in practice; wait until the socket is readable, bounded.
  std::optional<ema::control::PositionMeasurement> poll_after_send() {
    for (int i = 0; i < 200 && !source_->readable(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return source_->poll();
  }

  std::unique_ptr<UdpPositionSource> source_;
  std::unique_ptr<UdpPositionSender> sender_;
};

TEST_F(drivers_udp_Loopback, NothingSentPollsEmptyWithoutBlocking) {
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(source_->poll().has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(50));
}

TEST_F(drivers_udp_Loopback, AcceptedDatagramIsShiftedOntoTheLoopClock) {
  send(7, 2.5e-3);
  const auto m = poll_after_send();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sequence, 7U);
  EXPECT_EQ(m->position_m[0], 2.5e-3);
  EXPECT_EQ(m->timestamp_ns, 5'007 - 1'000);  // datagram stamp minus the configured offset
  EXPECT_EQ(source_->stats().received, 1U);
}

TEST_F(drivers_udp_Loopback, DuplicatesAndReorderedDatagramsAreRejectedAndCounted) {
  send(10);
  ASSERT_TRUE(poll_after_send());
  send(10);  // duplicate
  EXPECT_FALSE(poll_after_send());
  send(9);  // older than the last accepted
  EXPECT_FALSE(poll_after_send());
  send(11);
  EXPECT_TRUE(poll_after_send());
  EXPECT_EQ(source_->stats().rejected_duplicate, 1U);
  EXPECT_EQ(source_->stats().rejected_reordered, 1U);
  EXPECT_EQ(source_->stats().received, 2U);
}

TEST_F(drivers_udp_Loopback, SequenceWrapIsNewerNotReordered) {
  send(0xFFFFFFFFU, 1e-3, 10'000);
  ASSERT_TRUE(poll_after_send());
  send(0, 1e-3, 20'000);  // 0 - 0xFFFFFFFF = +1 modulo 2^32; the stamp goes on, 10 us later
  EXPECT_TRUE(poll_after_send());
  EXPECT_EQ(source_->stats().rejected_reordered, 0U);
}

TEST_F(drivers_udp_Loopback, NewestOfSeveralPendingIsHandedOver) {
  send(1);
  send(2);
  send(3);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto m = source_->poll();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sequence, 3U);
  EXPECT_EQ(source_->counters().superseded, 2U);
}

TEST_F(drivers_udp_Loopback, ShortLongCorruptedWrongVersionAndWrongAxesAreCountedByReason) {
  std::array<std::uint8_t, kDatagramLen> b{};
  PositionDatagram d;
  d.axes = 1;
  d.sequence = 1;
  encode(d, b);
  ASSERT_TRUE(sender_->send_raw(b.data(), kDatagramLen - 4));  // short
  std::array<std::uint8_t, kDatagramLen + 8> longer{};
  std::copy(b.begin(), b.end(), longer.begin());
  ASSERT_TRUE(sender_->send_raw(longer.data(), longer.size()));  // long
  auto bad = b;
  bad[30] ^= 0x10;
  ASSERT_TRUE(sender_->send_raw(bad.data(), bad.size()));  // corrupted
  bad = b;
  bad[4] = 9;
  ASSERT_TRUE(sender_->send_raw(bad.data(), bad.size()));  // wrong version
  PositionDatagram two_axes;
  two_axes.axes = 2;
  encode(two_axes, bad);
  ASSERT_TRUE(sender_->send_raw(bad.data(), bad.size()));  // axis count mismatch
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(source_->poll());
  const UdpSourceCounters& c = source_->counters();
  EXPECT_EQ(c.datagrams, 5U);
  EXPECT_EQ(c.wrong_length, 2U);
  EXPECT_EQ(c.wrong_crc, 1U);
  EXPECT_EQ(c.wrong_version, 1U);
  EXPECT_EQ(c.bad_value, 1U);
  EXPECT_EQ(source_->stats().rejected_malformed, 5U);
  EXPECT_EQ(source_->stats().received, 0U);
}

TEST_F(drivers_udp_Loopback, NonFinitePositionIsHandedToTheLoopAndCountedAsNonFinite) {
  send(4, std::nan(""));
  const auto m = poll_after_send();
  ASSERT_TRUE(m);  // the loop's finite check latches the fault in this cycle, not the staleness later
  EXPECT_TRUE(std::isnan(m->position_m[0]));
  EXPECT_EQ(m->sequence, 4U);
  EXPECT_EQ(source_->stats().rejected_non_finite, 1U);
  EXPECT_EQ(source_->stats().received, 0U);
}

TEST_F(drivers_udp_Loopback, InfinitePositionIsHandedOverLikeNan) {
  send(4, std::numeric_limits<double>::infinity());
  const auto m = poll_after_send();
  ASSERT_TRUE(m);
  EXPECT_FALSE(m->position_m.allFinite());
  EXPECT_EQ(source_->stats().rejected_non_finite, 1U);
}

TEST_F(drivers_udp_Loopback, NonFiniteQualityComesWithANanPosition) {
  PositionDatagram d;
  d.axes = 1;
  d.sequence = 5;
  d.position_m[0] = 1e-3;
  d.quality = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(sender_->send(d));
  const auto m = poll_after_send();
  ASSERT_TRUE(m);
  // The loop checks the position for finiteness: the finite position of an untrustworthy frame must not
  // pass that check.
  EXPECT_TRUE(std::isnan(m->position_m[0]));
  EXPECT_EQ(source_->stats().rejected_non_finite, 1U);
  EXPECT_EQ(source_->stats().received, 0U);
}

TEST_F(drivers_udp_Loopback, NanInAnUnusedAxisSlotComesWithANanPosition) {
  // The encoder zeroes unused slots, so write the datagram by hand: one axis, NaN in slot 2 (bytes 36..43).
  std::array<std::uint8_t, kDatagramLen> b{};
  PositionDatagram d;
  d.axes = 1;
  d.sequence = 6;
  d.position_m[0] = 1e-3;
  encode(d, b);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(b.data() + 36, &nan, sizeof nan);
  const std::uint32_t crc = crc32_ieee(std::span<const std::uint8_t>(b.data(), 52));
  std::memcpy(b.data() + 52, &crc, sizeof crc);
  ASSERT_TRUE(sender_->send_raw(b.data(), b.size()));
  const auto m = poll_after_send();
  ASSERT_TRUE(m);
  EXPECT_TRUE(std::isnan(m->position_m[0]));
  EXPECT_EQ(source_->stats().rejected_non_finite, 1U);
}

TEST_F(drivers_udp_Loopback, NonFiniteWinsOverALaterFiniteOneInTheSamePoll) {
  send(1, std::nan(""));
  send(2, 1e-3);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto m = source_->poll();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sequence, 1U);
  EXPECT_TRUE(std::isnan(m->position_m[0]));
  EXPECT_EQ(source_->counters().superseded, 1U);  // the finite one, accepted but not handed over
  EXPECT_EQ(source_->stats().received, 0U);
  // Sticky for that poll only: the next finite datagram is handed over as usual.
  send(3, 2e-3);
  const auto next = poll_after_send();
  ASSERT_TRUE(next);
  EXPECT_EQ(next->position_m[0], 2e-3);
  EXPECT_EQ(source_->stats().received, 1U);
}

TEST_F(drivers_udp_Loopback, NonFiniteWinsOverAnEarlierFiniteOneInTheSamePoll) {
  send(1, 1e-3);
  send(2, std::nan(""));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto m = source_->poll();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sequence, 2U);
  EXPECT_TRUE(std::isnan(m->position_m[0]));
  EXPECT_EQ(source_->counters().superseded, 1U);
  EXPECT_EQ(source_->stats().received, 0U);
}

TEST_F(drivers_udp_Loopback, NonFiniteDatagramAdvancesTheSequence) {
  send(1, std::nan(""));
  ASSERT_TRUE(poll_after_send());
  send(1, 1e-3);  // same sequence as the non-finite one: a duplicate
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->stats().rejected_duplicate, 1U);
}

TEST_F(drivers_udp_Loopback, NonFiniteButOutOfOrderCorruptedOrWrongAxesIsNotHandedOver) {
  send(10);
  ASSERT_TRUE(poll_after_send());
  send(9, std::nan(""));  // older than the last accepted: reordered, whatever it carries
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->stats().rejected_reordered, 1U);
  std::array<std::uint8_t, kDatagramLen> b{};
  PositionDatagram d;
  d.axes = 1;
  d.sequence = 11;
  d.position_m[0] = std::nan("");
  encode(d, b);
  b[9] ^= 0x01;  // sequence bit flipped on the way: the CRC fails before the value is looked at
  ASSERT_TRUE(sender_->send_raw(b.data(), b.size()));
  EXPECT_FALSE(poll_after_send());
  d.axes = 2;  // the configured source has one axis
  d.position_m[1] = 0.0;
  encode(d, b);
  ASSERT_TRUE(sender_->send_raw(b.data(), b.size()));
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->counters().wrong_crc, 1U);
  EXPECT_EQ(source_->counters().bad_value, 1U);
  EXPECT_EQ(source_->stats().rejected_non_finite, 0U);
}

// [can] position_clock = "estimated" over a real socket: stamps on a remote clock 3 s ahead of this host's
// CLOCK_MONOTONIC, taken just before sending, so each pair's delay is the loopback's and the poll's. The
// source exposes the estimate (the controller's exit summary prints it) and counts the window's restart
// when the remote clock is set ahead by more than the step threshold.
TEST(drivers_udp_EstimatedClock, TheEstimateOfARemoteClockAndItsStepAreExposed) {
  UdpSourceOptions o;
  o.clock = ema::drivers::clock_sync::ClockMode::kEstimated;
  auto r = UdpPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  auto s = UdpPositionSender::create("127.0.0.1", r.source->port());
  ASSERT_TRUE(s.sender) << s.error;
  const auto mono_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
  constexpr std::int64_t kAhead = 3'000'000'000;
  std::int64_t shift = kAhead, last = 0;
  for (std::uint32_t seq = 1; seq <= 40; ++seq) {
    if (seq == 31) shift += 100'000'000;  // set ahead by 100 ms, twice the step threshold
    PositionDatagram d;
    d.axes = 1;
    d.sequence = seq;
    d.timestamp_ns = last = mono_ns() + shift;
    ASSERT_TRUE(s.sender->send(d));
    for (int i = 0; i < 200 && !r.source->readable(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_TRUE(r.source->poll()) << seq;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const auto& e = r.source->clock().estimator();
  EXPECT_EQ(r.source->clock().mode(), ema::drivers::clock_sync::ClockMode::kEstimated);
  EXPECT_EQ(r.source->newest_stamp_ns(), last);
  EXPECT_EQ(e.steps(), 1U);
  EXPECT_EQ(e.size(), 10U);  // the pairs since the step
  // local - remote is -(3 s + 100 ms) plus the smallest delay of the window: the loopback's and the
  // poll's, microseconds; 20 ms allows a loaded host's scheduling and cannot hide the step.
  const std::int64_t offset = e.offset_ns(last);
  EXPECT_GE(offset, -(kAhead + 100'000'000));
  EXPECT_LT(offset, -(kAhead + 100'000'000) + 20'000'000);
}

TEST(drivers_udp_SourceCreate, BadAddressAndBusyPortNameTheProblem) {
  UdpSourceOptions o;
  o.bind_address = "not-an-address";
  EXPECT_NE(UdpPositionSource::create(o).error.find("not-an-address"), std::string::npos);
  UdpSourceOptions a;
  auto first = UdpPositionSource::create(a);
  ASSERT_TRUE(first.source);
  a.port = first.source->port();
  const auto second = UdpPositionSource::create(a);
  EXPECT_FALSE(second.source);
  EXPECT_NE(second.error.find(std::to_string(a.port)), std::string::npos);
}

}  // namespace
