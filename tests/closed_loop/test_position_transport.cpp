// Closed loop over OpenIGTLink against the UDP datagram path, in process: the feasible scenario's
// simulated tracker (100 Hz, 10 ms latency, 10 um noise) relayed to the loop through real sockets on
// loopback, once through the OpenIGTLink source (TRANSFORM, millimetres, server role) and once through
// the UDP datagram source, at the same rate and latency (the relay waits for each frame to come out of
// the source under test before the cycle goes on, so the transport adds no delay in virtual time).
//
// Expected: the same frames reach the estimator both ways. What differs is OpenIGTLink's float32
// millimetres: at positions within the +/-5 cm workspace a float32 of at most 50 mm is within
// 50 * 2^-24 mm = 3e-9 m of the double the datagram carries, 3e-4 of the 10 um noise; the tracking RMS
// moves by far less than the 1.2x allowed.
#include "drivers/igtl/igtl_position_source.hpp"
#include "drivers/igtl/igtl_publisher.hpp"
#include "drivers/udp/udp_position_sender.hpp"
#include "drivers/udp/udp_position_source.hpp"
#include "sim_fixture.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace ema {
namespace {

// Virtual time starts at 0, which OpenIGTLink reads as "no timestamp": every stamp is sent 1000 s later,
// and the sources' loop epoch (clock = same) takes the 1000 s off again.
constexpr std::int64_t kStampOffsetNs = 1'000'000'000'000;

/// Sends each frame the simulated tracker hands over through `send`, then polls `through` (the source
/// under test, on real sockets) until that frame comes out, and hands the loop what came out.
class Relay final : public hal::PositionSource {
 public:
  Relay(hal::PositionSource& tracker, hal::PositionSource& through,
        std::function<void(const control::PositionMeasurement&)> send)
      : tracker_(tracker), through_(through), send_(std::move(send)) {}
  std::optional<control::PositionMeasurement> poll() override {
    const auto m = tracker_.poll();
    if (!m) return through_.poll();
    send_(*m);
    ++sent_;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < until) {
      if (auto r = through_.poll()) return r;
      std::this_thread::yield();
    }
    ADD_FAILURE() << "frame " << sent_ << " did not come through";
    return std::nullopt;
  }
  hal::PositionSourceStats stats() const override { return through_.stats(); }
  std::uint64_t sent() const { return sent_; }

 private:
  hal::PositionSource& tracker_;
  hal::PositionSource& through_;
  std::function<void(const control::PositionMeasurement&)> send_;
  std::uint64_t sent_ = 0;
};

firmware::RunSummary run_over_igtl(const firmware::Scenario& cfg, std::uint64_t& received) {
  drivers::igtl::IgtlSourceOptions o;
  o.link.port = 0;
  o.axes = cfg.axes;
  o.clock = drivers::clock_sync::ClockMode::kSame;
  o.loop_epoch_ns = kStampOffsetNs;
  // Virtual time runs hundreds of times faster than real time: the flood limit, a real-time rate, is
  // lifted so that it drops nothing here (AFloodBeyondTheRateLimitIsCountedAndDropped tests it).
  o.max_message_rate_hz = 1e9;
  auto source = drivers::igtl::IgtlPositionSource::create(o);
  EXPECT_TRUE(source.source) << source.error;
  drivers::igtl::PublisherOptions p;
  p.port = source.source->port();
  std::string error;
  auto tracker = drivers::igtl::IgtlPublisher::create(p, error);
  EXPECT_TRUE(tracker) << error;
  for (int i = 0; i < 200 && !tracker->connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const firmware::RunSummary s = firmware::run_simulation(cfg, {}, nullptr, [&](hal::PositionSource& sensor) {
    return std::make_unique<Relay>(sensor, *source.source, [&](const control::PositionMeasurement& m) {
      Eigen::Vector3d mm = Eigen::Vector3d::Zero();
      for (int k = 0; k < cfg.axes; ++k) mm(k) = m.position_m[k] * 1e3;
      EXPECT_TRUE(tracker->send(mm, m.timestamp_ns + kStampOffsetNs));
    });
  });
  received = source.source->stats().received;
  return s;
}

firmware::RunSummary run_over_udp(const firmware::Scenario& cfg, std::uint64_t& received) {
  drivers::udp::UdpSourceOptions o;
  o.axes = cfg.axes;
  o.tracker_to_loop_offset_ns = kStampOffsetNs;
  auto source = drivers::udp::UdpPositionSource::create(o);
  EXPECT_TRUE(source.source) << source.error;
  auto sender = drivers::udp::UdpPositionSender::create("127.0.0.1", source.source->port());
  EXPECT_TRUE(sender.sender) << sender.error;
  const firmware::RunSummary s = firmware::run_simulation(cfg, {}, nullptr, [&](hal::PositionSource& sensor) {
    return std::make_unique<Relay>(sensor, *source.source, [&](const control::PositionMeasurement& m) {
      drivers::udp::PositionDatagram d;
      d.axes = static_cast<std::uint8_t>(cfg.axes);
      d.sequence = m.sequence;
      d.timestamp_ns = m.timestamp_ns + kStampOffsetNs;
      for (int k = 0; k < cfg.axes; ++k) d.position_m[static_cast<std::size_t>(k)] = m.position_m[k];
      d.quality = static_cast<float>(m.quality);
      EXPECT_TRUE(sender.sender->send(d));
    });
  });
  received = source.source->stats().received;
  return s;
}

TEST(PositionTransport, TrackingOverOpenIgtlinkIsWithinOnePointTwoOfTheDatagramPath) {
  for (const char* name : {"feasible_eq29_1d.toml", "feasible_eq29_2d.toml"}) {
    const firmware::Scenario cfg = testing::shipped(name);
    std::uint64_t igtl_frames = 0, udp_frames = 0;
    const firmware::RunSummary igtl = run_over_igtl(cfg, igtl_frames);
    const firmware::RunSummary udp = run_over_udp(cfg, udp_frames);
    std::printf("%s: RMS over OpenIGTLink %.3f um, over UDP %.3f um, ratio %.4f; frames %llu and %llu\n", name,
                igtl.rms_error_m * 1e6, udp.rms_error_m * 1e6, igtl.rms_error_m / udp.rms_error_m,
                static_cast<unsigned long long>(igtl_frames), static_cast<unsigned long long>(udp_frames));
    EXPECT_EQ(igtl.verdict, firmware::Verdict::kTracked) << name;
    EXPECT_EQ(udp.verdict, firmware::Verdict::kTracked) << name;
    // Every frame of the 100 Hz tracker over the run came through both ways.
    EXPECT_EQ(igtl_frames, udp_frames) << name;
    EXPECT_GE(static_cast<double>(igtl_frames), 0.99 * cfg.sim.duration_s * cfg.sim.sensor.rate_hz) << name;
    EXPECT_LE(igtl.rms_error_m, 1.2 * udp.rms_error_m) << name;
  }
}

}  // namespace
}  // namespace ema
