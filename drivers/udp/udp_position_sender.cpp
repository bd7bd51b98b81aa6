#include "drivers/udp/udp_position_sender.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ema::drivers::udp {

UdpPositionSender::CreateResult UdpPositionSender::create(const std::string& host, std::uint16_t port,
                                                          std::shared_ptr<const DatagramKey> key) {
  const std::string where = host + ":" + std::to_string(port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1)
    return {nullptr, "position sender: '" + host + "' is not an IPv4 address"};
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s < 0) return {nullptr, "position sender " + where + ": socket: " + std::strerror(errno)};
  // connect() fixes the destination, so send() needs no address and ICMP errors are reported.
  if (::connect(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(s);
    return {nullptr, "position sender " + where + ": connect: " + std::strerror(e)};
  }
  return {std::unique_ptr<UdpPositionSender>(new UdpPositionSender(s, std::move(key))), {}};
}

UdpPositionSender::~UdpPositionSender() { ::close(sock_); }

bool UdpPositionSender::send(const PositionDatagram& d) {
  if (key_) {
    std::array<std::uint8_t, kDatagramMacLen> signed_buf{};
    encode(d, *key_, signed_buf);
    return send_raw(signed_buf.data(), signed_buf.size());
  }
  std::array<std::uint8_t, kDatagramLen> buf{};
  encode(d, buf);
  return send_raw(buf.data(), buf.size());
}

bool UdpPositionSender::send_raw(const std::uint8_t* bytes, std::size_t len) {
  if (::send(sock_, bytes, len, MSG_DONTWAIT) == static_cast<ssize_t>(len)) {
    ++counters_.sent;
    return true;
  }
  // ECONNREFUSED: nobody listening yet (the controller starts after the bench); not fatal.
  ++counters_.errors;
  return false;
}

}  // namespace ema::drivers::udp
