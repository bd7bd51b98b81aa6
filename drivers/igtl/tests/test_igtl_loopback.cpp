// The OpenIGTLink source on real TCP sockets over loopback, against the library-based publisher: the
// coil-frame conversion, each rejection counted, the flood limit, the allow-list, the client role with
// its reconnection, and the estimated clock.
#include "drivers/igtl/igtl_position_source.hpp"
#include "drivers/igtl/igtl_publisher.hpp"
#include "drivers/igtl/tests/igtl_test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

namespace ema::drivers::igtl {
namespace {

using testing::loopback_server;
using testing::poll_until;
using Measurements = std::vector<control::PositionMeasurement>;

std::unique_ptr<IgtlPublisher> client_to(std::uint16_t port, MessageKind kind = MessageKind::kTransform) {
  PublisherOptions p;
  p.role = LinkRole::kClient;
  p.port = port;
  p.kind = kind;
  std::string error;
  auto pub = IgtlPublisher::create(p, error);
  EXPECT_TRUE(pub) << error;
  return pub;
}

bool connect(IgtlPublisher& pub) {
  for (int i = 0; i < 200 && !pub.connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return pub.connected();
}

TEST(IgtlSource, ATransformArrivesInTheCoilFrameWithItsTimestamp) {
  IgtlSourceOptions o = loopback_server(2);
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t(0, 3) = 0.01;
  ASSERT_FALSE(make_frame_transform(t, 1e-3, o.frame));
  o.loop_epoch_ns = monotonic_ns();
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  auto pub = client_to(r.source->port());
  ASSERT_TRUE(connect(*pub));
  const std::int64_t stamp = monotonic_ns();
  ASSERT_TRUE(pub->send(Eigen::Vector3d(10, 0, 0), stamp));
  Measurements got;
  ASSERT_TRUE(poll_until(*r.source, got, [](const Measurements& m) { return !m.empty(); }));
  // 10 mm along the tracker's x = 0.01 m, turned 90 degrees about z onto y, plus 0.01 m along x.
  EXPECT_NEAR(got[0].position_m(0), 0.01, 1e-12);
  EXPECT_NEAR(got[0].position_m(1), 0.01, 1e-12);
  // clock = same: the stamp minus the loop's epoch, to the nanosecond the 32.32 format keeps (0.23 ns).
  EXPECT_NEAR(static_cast<double>(got[0].timestamp_ns), static_cast<double>(stamp - o.loop_epoch_ns), 1.0);
  EXPECT_GE(got[0].arrival_ns, got[0].timestamp_ns);
  EXPECT_EQ(r.source->stats().received, 1U);
}

TEST(IgtlSource, AMessageWithoutATimestampIsTimedByItsArrivalAndCounted) {
  IgtlSourceOptions o = loopback_server(3);
  o.loop_epoch_ns = monotonic_ns();
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  auto pub = client_to(r.source->port());
  ASSERT_TRUE(connect(*pub));
  // Timestamp 0 is OpenIGTLink's "none" (the publisher writes it explicitly). One message a poll: a poll
  // hands over the newest only.
  Measurements got;
  ASSERT_TRUE(pub->send(Eigen::Vector3d(1, 2, 3), 0));
  ASSERT_TRUE(poll_until(*r.source, got, [](const Measurements& m) { return m.size() >= 1; }));
  ASSERT_TRUE(pub->send(Eigen::Vector3d(1, 2, 3), monotonic_ns()));
  ASSERT_TRUE(poll_until(*r.source, got, [](const Measurements& m) { return m.size() >= 2; }));
  EXPECT_EQ(got[0].timestamp_ns, got[0].arrival_ns);
  EXPECT_LT(got[1].timestamp_ns, got[1].arrival_ns);  // stamped before it was sent
  EXPECT_EQ(r.source->counters().untimed.load(), 1U);
  EXPECT_EQ(r.source->counters().accepted.load(), 2U);
}

TEST(IgtlSource, EachBadMessageIsCountedAndNoneIsHandedOver) {
  IgtlSourceOptions o = loopback_server(1);
  o.decoder.device = "Tracker";
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  auto pub = client_to(r.source->port());
  ASSERT_TRUE(connect(*pub));
  const Eigen::Matrix4d good = Eigen::Matrix4d::Identity();
  const auto send = [&](const std::string& m) { ASSERT_TRUE(pub->send_raw(m.data(), static_cast<int>(m.size()))); };
  send(pack_message(MessageKind::kPosition, "Tracker", "", good, 0));   // wrong type
  send(pack_message(MessageKind::kTransform, "Needle", "", good, 0));   // wrong device
  std::string corrupt = pack_message(MessageKind::kTransform, "Tracker", "", good, 0);
  corrupt[kHeaderBytes + 1] = static_cast<char>(corrupt[kHeaderBytes + 1] ^ 0x01);
  send(corrupt);                                                           // CRC mismatch
  std::string sized = pack_message(MessageKind::kTransform, "Tracker", "", good, 0);
  sized[49] = 47;  // the header declares 47 bytes, the 47 that follow it (the 48th dropped)
  send(sized.substr(0, sized.size() - 1));                                 // body size against the type
  Eigen::Matrix4d scaled = good;
  scaled.topLeftCorner<3, 3>() *= 2.0;
  send(pack_message(MessageKind::kTransform, "Tracker", "", scaled, 0));  // non-rigid
  Eigen::Matrix4d marker = good;
  marker(0, 3) = 7.0;
  send(pack_message(MessageKind::kTransform, "Tracker", "", marker, 0));  // the one good message
  Measurements got;
  ASSERT_TRUE(poll_until(*r.source, got, [](const Measurements& m) { return !m.empty(); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (auto m = r.source->poll()) got.push_back(*m);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_DOUBLE_EQ(got[0].position_m(0), 7e-3);
  const IgtlSourceCounters& c = r.source->counters();
  EXPECT_EQ(c.wrong_type.load(), 1U);
  EXPECT_EQ(c.wrong_device.load(), 1U);
  EXPECT_EQ(c.wrong_crc.load(), 1U);
  EXPECT_EQ(c.wrong_body_size.load(), 1U);
  EXPECT_EQ(c.non_rigid.load(), 1U);
  EXPECT_EQ(c.messages.load(), 6U);
  EXPECT_EQ(r.source->stats().rejected_malformed, 5U);
  EXPECT_EQ(r.source->link_counters().connections.load(), 1U);  // every rejection kept the stream's framing
}

TEST(IgtlSource, ANonFinitePoseIsHandedOverAsNan) {
  auto r = IgtlPositionSource::create(loopback_server(1));
  ASSERT_TRUE(r.source) << r.error;
  auto pub = client_to(r.source->port());
  ASSERT_TRUE(connect(*pub));
  ASSERT_TRUE(pub->send(Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0), 0));
  Measurements got;
  ASSERT_TRUE(poll_until(*r.source, got, [](const Measurements& m) { return !m.empty(); }));
  EXPECT_TRUE(std::isnan(got[0].position_m(0)));
  EXPECT_EQ(r.source->stats().rejected_non_finite, 1U);
  EXPECT_EQ(r.source->stats().received, 0U);
}

// A flood: 2000 messages back to back against a 100 Hz limit with a 10-message burst. The token bucket
// admits at most 10 + 100 x (the flood's duration) + 1; the rest are counted and never decoded.
TEST(IgtlSource, AFloodBeyondTheRateLimitIsCountedAndDropped) {
  IgtlSourceOptions o = loopback_server(1);
  o.max_message_rate_hz = 100.0;
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  auto pub = client_to(r.source->port());
  ASSERT_TRUE(connect(*pub));
  const std::int64_t t0 = monotonic_ns();
  for (int i = 0; i < 2000; ++i) ASSERT_TRUE(pub->send(Eigen::Vector3d(i, 0, 0), 0));
  Measurements got;
  poll_until(*r.source, got, [&](const Measurements&) { return r.source->counters().messages.load() == 2000; });
  const double duration_s = static_cast<double>(monotonic_ns() - t0) * 1e-9;
  const IgtlSourceCounters& c = r.source->counters();
  ASSERT_EQ(c.messages.load(), 2000U);
  EXPECT_LE(static_cast<double>(c.accepted.load()), 10.0 + 100.0 * duration_s + 1.0);
  EXPECT_EQ(c.flood.load() + c.accepted.load() + c.ring_full.load(), 2000U);
  EXPECT_GT(c.flood.load(), 0U);
}

TEST(IgtlSource, APeerOffTheAllowListIsClosedUnread) {
  IgtlSourceOptions o = loopback_server(1);
  o.link.allowed_peers = {"127.0.0.2"};  // the publisher connects from 127.0.0.1
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  auto pub = client_to(r.source->port());
  for (int i = 0; i < 100 && r.source->link_counters().peers_refused.load() == 0; ++i) {
    pub->send(Eigen::Vector3d(1, 0, 0), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GE(r.source->link_counters().peers_refused.load(), 1U);
  EXPECT_EQ(r.source->link_counters().connections.load(), 0U);
  EXPECT_EQ(r.source->counters().messages.load(), 0U);
  EXPECT_FALSE(r.source->poll());
}

TEST(IgtlSource, BadOptionsAreRefusedByName) {
  IgtlSourceOptions o = loopback_server(1);
  o.link.bind_address = "localhost";
  EXPECT_NE(IgtlPositionSource::create(o).error.find("'localhost' is not an IPv4 address"), std::string::npos);
  o = loopback_server(1);
  o.link.allowed_peers = {"10.0.0.300"};
  EXPECT_NE(IgtlPositionSource::create(o).error.find("allowed peer '10.0.0.300'"), std::string::npos);
  // A port in use fails at start-up, naming it.
  auto first = IgtlPositionSource::create(loopback_server(1));
  ASSERT_TRUE(first.source);
  o = loopback_server(1);
  o.link.port = first.source->port();
  const std::string e = IgtlPositionSource::create(o).error;
  EXPECT_NE(e.find(":" + std::to_string(o.link.port) + ": bind"), std::string::npos) << e;
}

// The client role against a tracking server that is restarted: the source reconnects by itself every
// reconnect period and the stream resumes; the gap is what the supervisor's stale timeout judges.
TEST(IgtlSource, TheClientReconnectsToARestartedTracker) {
  PublisherOptions p;
  p.role = LinkRole::kServer;
  p.port = 0;
  p.kind = MessageKind::kTrackingData;
  std::string error;
  auto tracker = IgtlPublisher::create(p, error);
  ASSERT_TRUE(tracker) << error;
  p.port = tracker->port();
  IgtlSourceOptions o = loopback_server(1);
  o.link.role = LinkRole::kClient;
  o.link.port = p.port;
  o.link.reconnect_period_s = 0.1;
  o.decoder.kind = MessageKind::kTrackingData;
  o.decoder.element = "Robot";
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  Measurements got;
  const auto stream_until = [&](double x_mm) {
    return poll_until(*r.source, got, [&](const Measurements& m) {
      tracker->send(Eigen::Vector3d(x_mm, 0, 0), 0);
      return !m.empty() && std::abs(m.back().position_m(0) - x_mm * 1e-3) < 1e-12;
    });
  };
  ASSERT_TRUE(stream_until(1.0));
  tracker.reset();  // the tracking computer stops
  const std::int64_t stopped = monotonic_ns();
  tracker = IgtlPublisher::create(p, error);  // and comes back on the same port
  ASSERT_TRUE(tracker) << error;
  ASSERT_TRUE(stream_until(2.0));
  std::printf("tracker restart to the first new pose: %.1f ms\n", static_cast<double>(monotonic_ns() - stopped) * 1e-6);
  EXPECT_EQ(r.source->link_counters().connections.load(), 2U);
  EXPECT_GE(r.source->link_counters().disconnects.load(), 1U);
}

// The tracker stamps on its own clock, 5 s ahead of this one: with clock = estimated the measurement
// comes back on the loop's clock. The fitted line lies under every (stamp, arrival) pair, so a mapped
// stamp is never later than its own arrival; on loopback its error against the true send instant is the
// least delay plus jitter, well under 20 ms.
TEST(IgtlSource, AnEstimatedClockRemovesTheTrackersOffset) {
  IgtlSourceOptions o = loopback_server(1);
  o.clock = clock_sync::ClockMode::kEstimated;
  o.loop_epoch_ns = monotonic_ns();
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  auto pub = client_to(r.source->port());
  ASSERT_TRUE(connect(*pub));
  constexpr std::int64_t kAheadNs = 5'000'000'000;
  Measurements got;
  std::vector<std::int64_t> sent;
  for (int i = 0; i < 50; ++i) {
    sent.push_back(monotonic_ns());
    ASSERT_TRUE(pub->send(Eigen::Vector3d(i + 1, 0, 0), sent.back() + kAheadNs));
    poll_until(*r.source, got, [&](const Measurements& m) { return m.size() == sent.size(); }, 2.0);
  }
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_LE(got[i].timestamp_ns, got[i].arrival_ns + 1) << i;  // + the rounding to whole ns
    EXPECT_NEAR(static_cast<double>(got[i].timestamp_ns), static_cast<double>(sent[i] - o.loop_epoch_ns), 20e6) << i;
  }
}

}  // namespace
}  // namespace ema::drivers::igtl
