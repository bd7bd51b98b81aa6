// The OpenIGTLink source against programs this project did not write: Debian's example tracker client
// (TRANSFORM at a given frame rate, Tracker/TrackerClient.cxx) and tracking-data server (TDATA after
// STT_TDATA, TrackingData/TrackingDataServer.cxx), compiled from /usr/share/doc/openigtlink-examples by
// this build. The expected poses are the examples' own formulas, recomputed here.
#include "drivers/igtl/igtl_position_source.hpp"
#include "drivers/igtl/tests/igtl_test_support.hpp"
#include "drivers/clock_sync/host_clock.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace ema::drivers::igtl {
namespace {

using Measurements = std::vector<control::PositionMeasurement>;

/// A child process with stdout and stderr in files; killed and reaped on destruction.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, (log + ".out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, (log + ".err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool running() const { return pid_ > 0; }
  std::string err() const {
    std::ifstream f(log_ + ".err");
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  std::string log_;
};

std::uint16_t free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(s);
  return ntohs(a.sin_port);
}

using clock_sync::realtime_minus_monotonic_ns;

/// [m] The examples' test position for angle phi (GetRandomTestMatrix): 50 cos, 50 sin, 50 cos [mm], float.
Eigen::Vector3d example_position_m(float phi) {
  const auto c = static_cast<float>(50.0 * static_cast<double>(std::cos(phi)));
  const auto s = static_cast<float>(50.0 * static_cast<double>(std::sin(phi)));
  return Eigen::Vector3d(c, s, c) * 1e-3;
}

// 0.1 um: the examples' positions are float32 millimetres near 50 (one ulp is 3.8e-6 mm); a cos/sin that
// rounds differently from the example's moves it by an ulp or two, far inside this.
constexpr double kPositionToleranceM = 1e-7;

TEST(IgtlExamples, TheExampleTrackerClientsTransformsReachTheServer) {
  IgtlSourceOptions o = testing::loopback_server(3);
  o.clock = clock_sync::ClockMode::kRealtime;  // the example stamps with gettimeofday
  o.loop_epoch_ns = monotonic_ns();
  o.realtime_minus_monotonic_ns = realtime_minus_monotonic_ns();
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  // <hostname> <port> <fps>: 50 frames per second, i.e. igtl::Sleep((int)(1000 / 50)) = 20 ms per frame.
  constexpr int kFps = 50;
  constexpr std::int64_t kIntervalNs = 1'000'000'000 / kFps;
  Child client({EMA_IGTL_TRACKER_CLIENT, "127.0.0.1", std::to_string(r.source->port()), std::to_string(kFps)},
               ::testing::TempDir() + "/igtl_tracker_client");
  ASSERT_TRUE(client.running());
  Measurements got;
  ASSERT_TRUE(testing::poll_until(*r.source, got, [](const Measurements& m) { return m.size() >= 40; }, 20.0))
      << got.size() << " received; " << client.err();
  // Frame k of the example is at phi = 0.2 k (accumulated in float); every frame arrives, in order.
  float phi = 0.0F;
  for (std::size_t k = 0; k < got.size(); ++k) {
    const Eigen::Vector3d want = example_position_m(phi);
    phi = phi + 0.2F;
    ASSERT_LT((got[k].position_m - want).cwiseAbs().maxCoeff(), kPositionToleranceM) << "frame " << k;
  }
  // Its stamps: gettimeofday before each send, then a sleep of at least the interval. So each stamp is at
  // least the interval after the previous one (less the clock's 1 us resolution), and no stamp is later
  // than its arrival (the example stamps before it sends; 1 us for the resolution again).
  double sum_ns = 0.0;
  for (std::size_t k = 1; k < got.size(); ++k) {
    const std::int64_t dt = got[k].timestamp_ns - got[k - 1].timestamp_ns;
    EXPECT_GE(dt, kIntervalNs - 1000) << "frame " << k;
    sum_ns += static_cast<double>(dt);
    EXPECT_GE(got[k].arrival_ns - got[k].timestamp_ns, -1000) << "frame " << k;
  }
  std::printf("example tracker client: %zu frames, mean stamp period %.2f ms (interval %lld ms), rate %.1f Hz\n",
              got.size(), sum_ns / static_cast<double>(got.size() - 1) * 1e-6,
              static_cast<long long>(kIntervalNs / 1'000'000),
              1e9 / (sum_ns / static_cast<double>(got.size() - 1)));
  EXPECT_EQ(r.source->stats().rejected_malformed, 0U);
  EXPECT_EQ(r.source->counters().untimed.load(), 0U);
}

TEST(IgtlExamples, TheClientReceivesTheExampleServersTrackingData) {
  const std::uint16_t port = free_port();
  Child server({EMA_IGTL_TRACKING_DATA_SERVER, std::to_string(port)}, ::testing::TempDir() + "/igtl_tdata_server");
  ASSERT_TRUE(server.running());
  IgtlSourceOptions o = testing::loopback_server(3);
  o.link.role = LinkRole::kClient;
  o.link.port = port;
  o.link.reconnect_period_s = 0.1;  // the example may still be starting
  o.link.stream_rate_hz = 25.0;     // STT_TDATA asks for a 40 ms resolution
  o.decoder.kind = MessageKind::kTrackingData;
  o.decoder.device = "Tracker";
  o.decoder.element = "Channel 0";
  o.loop_epoch_ns = monotonic_ns();
  auto r = IgtlPositionSource::create(o);
  ASSERT_TRUE(r.source) << r.error;
  Measurements got;
  ASSERT_TRUE(testing::poll_until(*r.source, got, [](const Measurements& m) { return m.size() >= 20; }, 20.0))
      << got.size() << " received; " << server.err();
  // The server's channel 0 is at phi0 = 0.1 k for its k-th message (accumulated in float).
  float phi = 0.0F;
  for (std::size_t k = 0; k < got.size(); ++k) {
    const Eigen::Vector3d want = example_position_m(phi);
    phi = phi + 0.1F;
    ASSERT_LT((got[k].position_m - want).cwiseAbs().maxCoeff(), kPositionToleranceM) << "message " << k;
  }
  // The server streams at the resolution our STT_TDATA asked for, and says so.
  EXPECT_NE(server.err().find("Interval = 40 (ms)"), std::string::npos) << server.err();
  // Nothing is asserted of its timestamps: the example never sets the header's, which the library leaves
  // uninitialised (usually 0, OpenIGTLink's "none"; whatever its memory held otherwise). The untimed path
  // is tested against the project's own publisher (test_igtl_loopback.cpp).
  double sum_ns = 0.0;
  for (std::size_t k = 1; k < got.size(); ++k) sum_ns += static_cast<double>(got[k].arrival_ns - got[k - 1].arrival_ns);
  std::printf("example tracking-data server: %zu messages, mean arrival period %.2f ms (asked 40 ms)\n", got.size(),
              sum_ns / static_cast<double>(got.size() - 1) * 1e-6);
}

}  // namespace
}  // namespace ema::drivers::igtl
