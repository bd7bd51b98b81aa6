// ema-monitor's end of the telemetry stream (docs/telemetry.md): a UDP socket, the decoder, and the
// bookkeeping that tells a lost datagram from a restarted controller.
#pragma once

#include "drivers/telemetry/telemetry_datagram.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace ema::monitor {

/// What the monitor has seen of the stream. A malformed datagram is counted by reason, never fatal.
struct StreamCounters {
  std::uint64_t datagrams = 0;  ///< everything received
  std::uint64_t accepted = 0;   ///< decoded without error
  std::array<std::uint64_t, drivers::telemetry::kDecodeErrorCount> rejected{};  ///< by DecodeError
  std::uint64_t lost = 0;       ///< datagrams missing between accepted sequence numbers of a session
  std::uint64_t sessions = 0;   ///< controller starts seen (the first one included)
  std::uint64_t stale = 0;      ///< accepted datagrams older than one already seen (reordered, duplicated)
};

/// What an accepted datagram means for the session.
enum class SessionChange : std::uint8_t { kSame, kFirst, kRestarted };

/// Session and sequence bookkeeping: pure, so that it is tested without a socket.
class StreamTracker {
 public:
  /// An accepted datagram's header; counts losses and sessions into c. Returns what it means, and
  /// sets stale when the datagram is older than one already seen in the same session (to be dropped).
  SessionChange on_header(const drivers::telemetry::Header& h, StreamCounters& c, bool& stale);
  std::optional<std::uint32_t> session() const { return session_; }

 private:
  std::optional<std::uint32_t> session_;
  std::uint32_t next_sequence_ = 0;
};

/// A bound UDP socket receiving telemetry datagrams.
class StreamReceiver {
 public:
  struct CreateResult {
    std::unique_ptr<StreamReceiver> receiver;
    std::string error;  ///< names the address, the port and the system's reason
  };
  static CreateResult create(const std::string& bind_address, std::uint16_t port);
  ~StreamReceiver();
  StreamReceiver(const StreamReceiver&) = delete;
  StreamReceiver& operator=(const StreamReceiver&) = delete;

  /// Waits up to timeout_ms for one datagram into buf; returns its length (0 for an empty one), or
  /// nothing when none came.
  std::optional<std::size_t> receive(std::array<std::uint8_t, 2048>& buf, int timeout_ms);

 private:
  explicit StreamReceiver(int fd) : fd_(fd) {}
  int fd_;
};

}  // namespace ema::monitor
