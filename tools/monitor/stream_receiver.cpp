#include "tools/monitor/stream_receiver.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ema::monitor {

SessionChange StreamTracker::on_header(const drivers::telemetry::Header& h, StreamCounters& c, bool& stale) {
  stale = false;
  if (!session_ || *session_ != h.session) {
    const SessionChange change = session_ ? SessionChange::kRestarted : SessionChange::kFirst;
    session_ = h.session;
    next_sequence_ = h.sequence + 1;
    ++c.sessions;
    return change;
  }
  // Unsigned distance: wraps with the 32-bit counter. Half the range ahead counts as a loss, behind as stale.
  const std::uint32_t ahead = h.sequence - next_sequence_;
  if (ahead >= 0x80000000U) {
    stale = true;
    ++c.stale;
    return SessionChange::kSame;
  }
  c.lost += ahead;
  next_sequence_ = h.sequence + 1;
  return SessionChange::kSame;
}

StreamReceiver::CreateResult StreamReceiver::create(const std::string& bind_address, std::uint16_t port) {
  const std::string where = "telemetry listen address " + bind_address + ":" + std::to_string(port);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, bind_address.c_str(), &a.sin_addr) != 1)
    return {nullptr, where + ": '" + bind_address + "' is not an IPv4 address"};
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return {nullptr, where + ": socket: " + std::strerror(errno)};
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd);
    return {nullptr, where + ": bind: " + std::strerror(e)};
  }
  return {std::unique_ptr<StreamReceiver>(new StreamReceiver(fd)), {}};
}

StreamReceiver::~StreamReceiver() { ::close(fd_); }

std::optional<std::size_t> StreamReceiver::receive(std::array<std::uint8_t, 2048>& buf, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) != 1) return std::nullopt;
  const ssize_t n = ::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT);
  // A datagram longer than the buffer arrives truncated to 2048 bytes, more than any valid one: the
  // decoder rejects it by its length.
  if (n < 0) return std::nullopt;
  return static_cast<std::size_t>(n);
}

}  // namespace ema::monitor
