// The tracker's end of the position stream: a non-blocking UDP socket sending position datagrams.
#pragma once

#include "drivers/udp/position_datagram.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace ema::drivers::udp {

struct UdpSenderCounters {
  std::uint64_t sent = 0;
  std::uint64_t errors = 0;  ///< the kernel refused a datagram (queue full, no route...): dropped
};

class UdpPositionSender final {
 public:
  struct CreateResult {
    std::unique_ptr<UdpPositionSender> sender;
    std::string error;
  };
  /// Target host (IPv4 literal) and port; with a key every datagram goes as version 2, signed (the
  /// receiver's [can] position_key_file holds the same key). Start-up only (allocates).
  static CreateResult create(const std::string& host, std::uint16_t port,
                             std::shared_ptr<const DatagramKey> key = nullptr);

  ~UdpPositionSender();
  UdpPositionSender(const UdpPositionSender&) = delete;
  UdpPositionSender& operator=(const UdpPositionSender&) = delete;

  /// Encodes (version 2 with the key, version 1 without) and sends one datagram without blocking.
  /// Returns false when the kernel refused it.
  bool send(const PositionDatagram& d);
  /// Sends raw bytes (fault injection and tests: short, long or corrupted datagrams).
  bool send_raw(const std::uint8_t* bytes, std::size_t len);

  const UdpSenderCounters& counters() const { return counters_; }
  bool signs() const { return key_ != nullptr; }  ///< datagrams go as version 2, with the key's tag

 private:
  UdpPositionSender(int sock, std::shared_ptr<const DatagramKey> key) : sock_(sock), key_(std::move(key)) {}
  int sock_;
  std::shared_ptr<const DatagramKey> key_;
  UdpSenderCounters counters_{};
};

}  // namespace ema::drivers::udp
