// The OpenIGTLink connection of the position source, in either role, on the receiver thread:
//   server  listens on a configured IPv4 address and port (18944, 3D Slicer's default) and accepts a
//           tracker whose address is allow-listed; a newer allowed connection replaces the current one
//           (a restarted tracker's old connection may linger half-open);
//   client  connects to a tracking server (PlusServer-style), asks for the stream (STT_TDATA or
//           STT_TRANSFORM with the configured frame interval) and reconnects every reconnect period.
// The accepted or connected socket is handed to the library's igtl::Socket, which sends and receives.
// Blocking calls, with 100 ms timeouts so that stop() is seen: never on the real-time thread.
#pragma once

#include "drivers/igtl/igtl_decoder.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ema::drivers::igtl {

enum class LinkRole : std::uint8_t { kServer, kClient };

struct LinkOptions {
  LinkRole role = LinkRole::kServer;
  std::string bind_address = "127.0.0.1";  ///< server: the IPv4 address listened on
  std::string host = "127.0.0.1";          ///< client: the tracking server's IPv4 address
  std::uint16_t port = 18944;              ///< server: port listened on (0: the kernel picks); client: server's
  std::vector<std::string> allowed_peers{"127.0.0.1"};  ///< server: IPv4 addresses accepted
  double reconnect_period_s = 0.5;         ///< client: wait between connection attempts
  double stream_rate_hz = 100.0;           ///< client: the frame rate asked with STT_*
  std::string stream_type = "TDATA";       ///< client: STT_ + this is sent after connecting
};

/// Connection counters (written by the receiver thread, read by any).
struct LinkCounters {
  std::atomic<std::uint64_t> connections{0};     ///< accepted or established
  std::atomic<std::uint64_t> disconnects{0};     ///< connections lost or closed for a framing error
  std::atomic<std::uint64_t> peers_refused{0};   ///< server: connections from addresses not allow-listed
  std::atomic<std::uint64_t> connect_failures{0};  ///< client: attempts that failed
  std::atomic<bool> connected{false};
};

/// What the link hands its owner for each message: the header and the body read in full, or a header
/// refused by the decoder (whose body the link skipped).
using MessageSink = std::function<void(const HeaderCheck&, std::span<const std::uint8_t> body, std::int64_t arrival_ns)>;

class IgtlLink {
 public:
  /// Validates the options and, for a server, binds and listens (so that a port in use fails start-up).
  /// The error names the address, the port and the step.
  static std::unique_ptr<IgtlLink> create(const LinkOptions& options, IgtlDecoder& decoder, std::string& error);
  ~IgtlLink();
  IgtlLink(const IgtlLink&) = delete;
  IgtlLink& operator=(const IgtlLink&) = delete;

  /// Runs until stop is set: connects or accepts, reads messages, checks each header with the decoder
  /// and passes it to sink; reconnects after a loss. The receiver thread's body.
  void run(const std::atomic<bool>& stop, const MessageSink& sink);

  std::uint16_t port() const { return port_; }  ///< server: the bound port
  const LinkCounters& counters() const { return counters_; }

 private:
  IgtlLink(const LinkOptions& options, IgtlDecoder& decoder, int listen_fd, std::uint16_t port);
  struct Conn;
  bool accept_one(std::unique_ptr<Conn>& conn);
  std::unique_ptr<Conn> connect_client(const std::atomic<bool>& stop);
  /// Reads one message; false when the connection is to be closed.
  bool read_message(Conn& c, const std::atomic<bool>& stop, const MessageSink& sink);

  LinkOptions options_;
  IgtlDecoder& decoder_;
  int listen_fd_;
  std::uint16_t port_;
  LinkCounters counters_;
  std::vector<std::uint32_t> allowed_;  ///< network byte order
  std::vector<std::uint8_t> body_;
};

/// [ns] CLOCK_MONOTONIC now.
std::int64_t monotonic_ns();

}  // namespace ema::drivers::igtl
