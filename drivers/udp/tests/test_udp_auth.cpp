// The keyed receiver on 127.0.0.1: forged, replayed, reordered, unauthenticated and not-allowed
// datagrams are each rejected and counted by name, and a flood of forged ones costs at most the per-poll
// cap per cycle without keeping the genuine ones out.
#include "drivers/udp/tests/test_key.hpp"
#include "drivers/udp/udp_position_sender.hpp"
#include "drivers/udp/udp_position_source.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <chrono>
#include <netinet/in.h>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>

namespace {

using namespace ema::drivers::udp;
using ema::drivers::udp::testing::counting_key;

constexpr std::int64_t kStampNs = 5'000'000'000;  // [ns] the first datagram's stamp (any tracker clock)
constexpr std::int64_t kPeriodNs = 10'000'000;    // [ns] 100 Hz tracker

class drivers_udp_Auth : public ::testing::Test {
 protected:
  void SetUp() override { open({}); }

  void open(std::vector<std::string> allow, int per_poll = 64) {
    UdpSourceOptions o;
    o.axes = 1;
    o.key = key_;
    o.allow = std::move(allow);
    o.max_datagrams_per_poll = per_poll;
    auto r = UdpPositionSource::create(o);
    ASSERT_TRUE(r.source) << r.error;
    source_ = std::move(r.source);
    auto s = UdpPositionSender::create("127.0.0.1", source_->port(), key_);
    ASSERT_TRUE(s.sender) << s.error;
    sender_ = std::move(s.sender);
    auto f = UdpPositionSender::create("127.0.0.1", source_->port(), counting_key(100));
    ASSERT_TRUE(f.sender) << f.error;
    forger_ = std::move(f.sender);
  }

  static PositionDatagram frame(std::uint32_t seq, std::int64_t stamp_ns) {
    PositionDatagram d;
    d.axes = 1;
    d.sequence = seq;
    d.timestamp_ns = stamp_ns;
    d.position_m[0] = 1e-3;
    return d;
  }
  // Frame seq of a 100 Hz tracker: stamped seq periods after the first.
  static PositionDatagram tracker_frame(std::uint32_t seq) { return frame(seq, kStampNs + seq * kPeriodNs); }

  std::optional<ema::control::PositionMeasurement> poll_after_send() {
    for (int i = 0; i < 200 && !source_->readable(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return source_->poll();
  }

  std::shared_ptr<const DatagramKey> key_ = counting_key();
  std::unique_ptr<UdpPositionSource> source_;
  std::unique_ptr<UdpPositionSender> sender_, forger_;
};

TEST_F(drivers_udp_Auth, SignedDatagramIsAccepted) {
  ASSERT_TRUE(sender_->send(tracker_frame(1)));
  const auto m = poll_after_send();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sequence, 1U);
  EXPECT_EQ(source_->stats().received, 1U);
  EXPECT_TRUE(source_->authenticated());
}

TEST_F(drivers_udp_Auth, ForgedWithAnotherKeyIsABadMac) {
  ASSERT_TRUE(forger_->send(tracker_frame(1)));
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->counters().bad_mac, 1U);
  EXPECT_EQ(source_->stats().rejected_unauthentic, 1U);
  EXPECT_EQ(source_->stats().rejected_malformed, 0U);
}

TEST_F(drivers_udp_Auth, VersionOneWhileKeyedIsUnauthenticated) {
  std::array<std::uint8_t, kDatagramLen> v1{};
  encode(tracker_frame(1), v1);
  ASSERT_TRUE(sender_->send_raw(v1.data(), v1.size()));
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->counters().unauthenticated, 1U);
  EXPECT_EQ(source_->stats().rejected_unauthentic, 1U);
}

TEST_F(drivers_udp_Auth, TheSameDatagramAgainIsADuplicate) {
  std::array<std::uint8_t, kDatagramMacLen> b{};
  encode(tracker_frame(1), *key_, b);
  ASSERT_TRUE(sender_->send_raw(b.data(), b.size()));
  ASSERT_TRUE(poll_after_send());
  ASSERT_TRUE(sender_->send_raw(b.data(), b.size()));  // recorded and sent again at once: same sequence
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->stats().rejected_duplicate, 1U);
  EXPECT_EQ(source_->counters().too_old, 0U);
}

TEST_F(drivers_udp_Auth, AnOldDatagramReplayedLaterIsTooOld) {
  std::array<std::uint8_t, kDatagramMacLen> recorded{};
  encode(tracker_frame(1), *key_, recorded);
  ASSERT_TRUE(sender_->send_raw(recorded.data(), recorded.size()));
  ASSERT_TRUE(poll_after_send());
  // 1.5 s of the stream later (frame 151, 150 periods of 10 ms after frame 1): frame 1 is 1.5 s older
  // than the newest accepted, beyond the default window of 1 s.
  ASSERT_TRUE(sender_->send(tracker_frame(151)));
  ASSERT_TRUE(poll_after_send());
  ASSERT_TRUE(sender_->send_raw(recorded.data(), recorded.size()));
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->counters().too_old, 1U);
  EXPECT_EQ(source_->stats().rejected_too_old, 1U);
  EXPECT_EQ(source_->stats().rejected_reordered, 0U);  // judged by its age before its sequence
}

TEST_F(drivers_udp_Auth, AnOldDatagramWhoseSequenceCameRoundIsStillTooOld) {
  // The sequence alone would take frame 1 as newer again once the last accepted one is 2^31 behind it
  // (the signed difference wraps); the window refuses it, since those 2^31 frames took time.
  ASSERT_TRUE(sender_->send(frame(0x80000002U, kStampNs + 200 * kPeriodNs)));
  ASSERT_TRUE(poll_after_send());
  ASSERT_TRUE(sender_->send(frame(1, kStampNs)));  // 1 - 0x80000002 = +0x7FFFFFFF modulo 2^32: "newer"
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->counters().too_old, 1U);  // 200 periods = 2 s older than the newest, window 1 s
  EXPECT_EQ(source_->stats().received, 1U);
}

TEST_F(drivers_udp_Auth, AReorderedDatagramWithinTheWindowIsReordered) {
  ASSERT_TRUE(sender_->send(tracker_frame(6)));
  ASSERT_TRUE(poll_after_send());
  ASSERT_TRUE(sender_->send(tracker_frame(5)));  // 10 ms older: within the window, older sequence
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->stats().rejected_reordered, 1U);
  EXPECT_EQ(source_->counters().too_old, 0U);
}

TEST_F(drivers_udp_Auth, ASenderOutsideTheAllowListIsCountedAndNotDecoded) {
  open({"127.0.0.2"});
  ASSERT_TRUE(sender_->send(tracker_frame(1)));  // sent from 127.0.0.1: signed, but not allowed
  EXPECT_FALSE(poll_after_send());
  EXPECT_EQ(source_->counters().not_allowed, 1U);
  EXPECT_EQ(source_->counters().bad_mac, 0U);
  EXPECT_EQ(source_->stats().rejected_unauthentic, 1U);
  // From 127.0.0.2 the same datagram is accepted.
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(s, 0);
  sockaddr_in from{};
  from.sin_family = AF_INET;
  ASSERT_EQ(inet_pton(AF_INET, "127.0.0.2", &from.sin_addr), 1);
  ASSERT_EQ(::bind(s, reinterpret_cast<const sockaddr*>(&from), sizeof from), 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(source_->port());
  ASSERT_EQ(inet_pton(AF_INET, "127.0.0.1", &to.sin_addr), 1);
  std::array<std::uint8_t, kDatagramMacLen> b{};
  encode(tracker_frame(2), *key_, b);
  ASSERT_EQ(::sendto(s, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
            static_cast<ssize_t>(b.size()));
  ::close(s);
  EXPECT_TRUE(poll_after_send());
  EXPECT_EQ(source_->counters().not_allowed, 1U);
}

TEST_F(drivers_udp_Auth, AFloodOfForgedDatagramsCostsTheCapPerPollAndGenuineOnesStillGetThrough) {
  // 80 rounds of 127 forged datagrams (another key, valid CRC: each costs a MAC check) then one genuine,
  // 128 queued per round (about 128 x 1 KiB of receive buffer with the kernel's overhead, within the
  // default 208 KiB, so none is dropped). With the cap of 64 per poll a round takes exactly two polls
  // of 64: the genuine one is the 64th datagram of the second.
  constexpr int kRounds = 80, kForged = 127, kCap = 64;
  std::uint64_t polls = 0;
  for (int round = 0; round < kRounds; ++round) {
    const auto seq = static_cast<std::uint32_t>(round + 1);
    for (int i = 0; i < kForged; ++i) ASSERT_TRUE(forger_->send(tracker_frame(seq)));
    ASSERT_TRUE(sender_->send(tracker_frame(seq)));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    for (int p = 0; p < 2; ++p) {
      const std::uint64_t before = source_->counters().datagrams;
      const auto m = source_->poll();
      ++polls;
      EXPECT_EQ(source_->counters().datagrams - before, static_cast<std::uint64_t>(kCap)) << "round " << round;
      EXPECT_EQ(m.has_value(), p == 1) << "round " << round;
      if (m) {
        EXPECT_EQ(m->sequence, seq);
      }
    }
  }
  EXPECT_FALSE(source_->poll());  // nothing left
  EXPECT_EQ(source_->counters().bad_mac, static_cast<std::uint64_t>(kRounds * kForged));  // 10,160
  EXPECT_EQ(source_->stats().received, static_cast<std::uint64_t>(kRounds));
  EXPECT_EQ(source_->counters().capped_polls, polls);
}

TEST(drivers_udp_AuthCreate, BadAllowListEntriesAndCapAreRefusedByName) {
  UdpSourceOptions o;
  o.allow = {"127.0.0.1", "tracker"};
  EXPECT_NE(UdpPositionSource::create(o).error.find("'tracker'"), std::string::npos);
  o.allow.assign(kMaxAllowedSenders + 1, "127.0.0.1");
  EXPECT_NE(UdpPositionSource::create(o).error.find("at most 16"), std::string::npos);
  o.allow.clear();
  o.max_datagrams_per_poll = 0;
  EXPECT_NE(UdpPositionSource::create(o).error.find("max_datagrams_per_poll"), std::string::npos);
}

}  // namespace
