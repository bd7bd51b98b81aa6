// The controller's end of the telemetry stream: a non-blocking UDP socket. Called from the logger thread,
// never from the loop; even there it never waits: a datagram the kernel cannot take at once is dropped
// and counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace ema::drivers::telemetry {

struct SenderCounters {
  std::uint64_t sent = 0;         ///< datagrams the kernel took
  std::uint64_t would_block = 0;  ///< the socket's send buffer was full (EAGAIN, ENOBUFS): dropped
  std::uint64_t refused = 0;      ///< the destination port reported unreachable (nobody listening yet)
  std::uint64_t errors = 0;       ///< any other refusal (no route, interface down): dropped
};

class TelemetrySender final {
 public:
  struct CreateResult {
    std::unique_ptr<TelemetrySender> sender;
    std::string error;  ///< names the destination and the system's reason
  };
  /// Destination: an IPv4 literal and a port. Start-up only (allocates).
  static CreateResult create(const std::string& host, std::uint16_t port);

  ~TelemetrySender();
  TelemetrySender(const TelemetrySender&) = delete;
  TelemetrySender& operator=(const TelemetrySender&) = delete;

  /// Sends one datagram without blocking; false when it was dropped (counted by reason).
  bool send(std::span<const std::uint8_t> bytes);

  const SenderCounters& counters() const { return counters_; }

 private:
  explicit TelemetrySender(int sock) : sock_(sock) {}
  int sock_;
  SenderCounters counters_{};
};

}  // namespace ema::drivers::telemetry
