#include "drivers/telemetry/telemetry_sender.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ema::drivers::telemetry {

TelemetrySender::CreateResult TelemetrySender::create(const std::string& host, std::uint16_t port) {
  const std::string where = "telemetry destination " + host + ":" + std::to_string(port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1)
    return {nullptr, where + ": '" + host + "' is not an IPv4 address"};
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s < 0) return {nullptr, where + ": socket: " + std::strerror(errno)};
  // connect() fixes the destination: send() needs no address, and an absent reader shows as ECONNREFUSED.
  if (::connect(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(s);
    return {nullptr, where + ": connect: " + std::strerror(e)};
  }
  return {std::unique_ptr<TelemetrySender>(new TelemetrySender(s)), {}};
}

TelemetrySender::~TelemetrySender() { ::close(sock_); }

bool TelemetrySender::send(std::span<const std::uint8_t> bytes) {
  if (::send(sock_, bytes.data(), bytes.size(), MSG_DONTWAIT) == static_cast<ssize_t>(bytes.size())) {
    ++counters_.sent;
    return true;
  }
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) ++counters_.would_block;
  else if (errno == ECONNREFUSED) ++counters_.refused;
  else ++counters_.errors;
  return false;
}

}  // namespace ema::drivers::telemetry
