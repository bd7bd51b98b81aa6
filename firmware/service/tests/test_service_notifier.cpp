// ServiceNotifier against a unix datagram socket this test owns, as the service manager's NOTIFY_SOCKET
// (sd_notify(3)): READY once the supervisor leaves waiting-for-drivers, STATUS on changes, WATCHDOG only
// when the cycle counter advanced, STOPPING at stop(). hil.notify runs the same with the controller
// over vcan.
#include "firmware/service/service_notifier.hpp"

#include "firmware/supervisor.hpp"

#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

using ema::firmware::SupervisorState;
using ema::firmware::service::LoopProgress;
using ema::firmware::service::ServiceNotifier;

/// A bound datagram socket in a fresh folder, named in NOTIFY_SOCKET with WATCHDOG_USEC for the test.
class NotifySocket {
 public:
  explicit NotifySocket(const char* watchdog_usec) {
    char dir[] = "/tmp/ema-notify.XXXXXX";
    dir_ = mkdtemp(dir);
    path_ = dir_ + "/notify.sock";
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    path_.copy(a.sun_path, sizeof a.sun_path - 1);
    EXPECT_EQ(bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    if (watchdog_usec) setenv("WATCHDOG_USEC", watchdog_usec, 1);
    unsetenv("WATCHDOG_PID");
  }
  ~NotifySocket() {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    close(fd_);
    unlink(path_.c_str());
    rmdir(dir_.c_str());
  }
  /// Every message received so far, one line each.
  std::vector<std::string> drain() {
    std::vector<std::string> out;
    char buf[4096];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      std::string msg(buf, static_cast<std::size_t>(n));
      std::size_t at = 0;
      while (at < msg.size()) {
        const std::size_t end = msg.find('\n', at);
        out.push_back(msg.substr(at, end == std::string::npos ? std::string::npos : end - at));
        if (end == std::string::npos) break;
        at = end + 1;
      }
    }
    return out;
  }

 private:
  std::string dir_, path_;
  int fd_ = -1;
};

int count(const std::vector<std::string>& v, const std::string& prefix) {
  int n = 0;
  for (const auto& m : v) n += m.rfind(prefix, 0) == 0;
  return n;
}

void wait_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// Messages until one starting with prefix arrived (or 10 s, on a host too loaded to schedule the
/// thread: the test then fails on the missing message, never on a time).
std::vector<std::string> until(NotifySocket& sock, const std::string& prefix) {
  std::vector<std::string> got;
  for (int i = 0; i < 1000 && count(got, prefix) == 0; ++i) {
    for (auto& m : sock.drain()) got.push_back(std::move(m));
    if (count(got, prefix) == 0) wait_s(0.01);
  }
  return got;
}

// WATCHDOG_USEC = 100 ms: a ping every 50 ms (half), the status looked at every 20 ms.
constexpr const char* kWatchdogUsec = "100000";
// A window of several polls and ping intervals, for what must not be said (slowness only says less).
constexpr double kSettle_s = 0.3;

TEST(ServiceNotifier, PingIntervalIsHalfTheWatchdog) {
  NotifySocket sock(kWatchdogUsec);
  LoopProgress p;
  ServiceNotifier n(p);
  EXPECT_EQ(n.ping_interval_ns(), 50'000'000);
}

TEST(ServiceNotifier, ReadyOnlyOnceTheSupervisorLeavesWaitingForDrivers) {
  NotifySocket sock(kWatchdogUsec);
  LoopProgress p;
  p.state = static_cast<std::uint8_t>(SupervisorState::kWaitingForDrivers);
  ServiceNotifier n(p);
  auto got = until(sock, "STATUS=supervisor waiting-for-drivers");
  wait_s(kSettle_s);
  for (auto& m : sock.drain()) got.push_back(m);
  EXPECT_EQ(count(got, "STATUS=supervisor waiting-for-drivers"), 1);
  EXPECT_EQ(count(got, "READY=1"), 0);
  p.state = static_cast<std::uint8_t>(SupervisorState::kIdle);
  got = until(sock, "READY=1");
  EXPECT_EQ(count(got, "READY=1"), 1);
  EXPECT_EQ(count(got, "STATUS=supervisor idle"), 1);
  // Back to waiting (an operator reset) and out again: READY was said once and stays said.
  p.state = static_cast<std::uint8_t>(SupervisorState::kWaitingForDrivers);
  got = until(sock, "STATUS=supervisor waiting-for-drivers");
  p.state = static_cast<std::uint8_t>(SupervisorState::kIdle);
  for (auto& m : until(sock, "STATUS=supervisor idle")) got.push_back(m);
  wait_s(kSettle_s);
  for (auto& m : sock.drain()) got.push_back(m);
  EXPECT_EQ(count(got, "READY=1"), 0);
}

TEST(ServiceNotifier, NoWatchdogPingWhileTheCycleCounterStandsStill) {
  NotifySocket sock(kWatchdogUsec);
  LoopProgress p;
  p.cycles = 7;
  ServiceNotifier n(p);
  until(sock, "STATUS=");  // the thread runs
  wait_s(kSettle_s);
  EXPECT_EQ(count(sock.drain(), "WATCHDOG=1"), 0);  // 6 ping intervals, no progress: no ping
  p.cycles = 8;
  auto got = until(sock, "WATCHDOG=1");
  wait_s(kSettle_s);
  for (auto& m : sock.drain()) got.push_back(m);
  EXPECT_EQ(count(got, "WATCHDOG=1"), 1);  // one advance since the last ping: one ping
}

TEST(ServiceNotifier, NoWatchdogPingsWithoutAWatchdog) {
  NotifySocket sock(nullptr);
  LoopProgress p;
  ServiceNotifier n(p);
  EXPECT_EQ(n.ping_interval_ns(), 0);
  for (int i = 0; i < 10; ++i) {
    p.cycles.fetch_add(1);
    wait_s(0.03);
  }
  EXPECT_EQ(count(sock.drain(), "WATCHDOG=1"), 0);
}

TEST(ServiceNotifier, StatusNamesTheLatchedFaultsAndStopSaysStopping) {
  NotifySocket sock(kWatchdogUsec);
  LoopProgress p;
  p.state = static_cast<std::uint8_t>(SupervisorState::kFault);
  p.faults = ema::firmware::kFaultDriverHeartbeat;
  ServiceNotifier n(p);
  EXPECT_EQ(count(until(sock, "STATUS="), "STATUS=supervisor fault, latched faults: driver-heartbeat"), 1);
  n.stop();
  n.stop();  // idempotent: said once
  EXPECT_EQ(count(sock.drain(), "STOPPING=1"), 1);
}

}  // namespace
