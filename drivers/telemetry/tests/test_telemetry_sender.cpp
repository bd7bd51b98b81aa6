// The telemetry sender over a real UDP socket on the loopback interface.
#include "drivers/telemetry/telemetry_datagram.hpp"
#include "drivers/telemetry/telemetry_sender.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>

namespace tlm = ema::drivers::telemetry;

namespace {

/// A bound loopback UDP socket on a port the kernel chose.
struct Receiver {
  int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  std::uint16_t port = 0;
  Receiver() {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ~Receiver() { ::close(fd); }
};

}  // namespace

TEST(TelemetrySender, RefusesADestinationThatIsNotAnIpv4Address) {
  const auto r = tlm::TelemetrySender::create("localhost:1", 47100);
  EXPECT_EQ(r.sender, nullptr);
  EXPECT_NE(r.error.find("'localhost:1' is not an IPv4 address"), std::string::npos) << r.error;
}

TEST(TelemetrySender, DeliversADatagramThatDecodes) {
  Receiver rx;
  auto r = tlm::TelemetrySender::create("127.0.0.1", rx.port);
  ASSERT_NE(r.sender, nullptr) << r.error;
  std::array<std::uint8_t, tlm::kMaxDatagramLen> buf{};
  const std::size_t n = tlm::encode_event({tlm::Kind::kEvent, 9, 1, 42}, {tlm::EventType::kStateChange, 255, 1, 0, 0}, buf);
  EXPECT_TRUE(r.sender->send(std::span<const std::uint8_t>(buf.data(), n)));
  pollfd p{rx.fd, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 2000), 1);
  std::array<std::uint8_t, 2048> in{};
  const ssize_t got = ::recv(rx.fd, in.data(), in.size(), 0);
  ASSERT_EQ(got, static_cast<ssize_t>(n));
  const tlm::Decoded d = tlm::decode(std::span<const std::uint8_t>(in.data(), static_cast<std::size_t>(got)));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.header.sequence, 1U);
  EXPECT_EQ(r.sender->counters().sent, 1U);
}

TEST(TelemetrySender, CountsAnAbsentReaderWithoutFailing) {
  std::uint16_t port = 0;
  {
    Receiver gone;  // a port that was free a moment ago, closed again: nobody listens on it
    port = gone.port;
  }
  auto r = tlm::TelemetrySender::create("127.0.0.1", port);
  ASSERT_NE(r.sender, nullptr) << r.error;
  std::array<std::uint8_t, 8> bytes{};
  // The first send succeeds locally; the ICMP port-unreachable it provokes makes a later one report
  // ECONNREFUSED, which is counted, never thrown.
  for (int i = 0; i < 10; ++i) r.sender->send(bytes);
  const auto& c = r.sender->counters();
  EXPECT_EQ(c.sent + c.refused + c.would_block + c.errors, 10U);
  EXPECT_GE(c.refused, 1U);
  EXPECT_EQ(c.errors, 0U);
}
