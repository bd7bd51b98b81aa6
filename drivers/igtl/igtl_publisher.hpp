// The tracker's end of OpenIGTLink: what ema-bench-sim and the tests use to publish a tool's pose as
// TRANSFORM, POSITION or TDATA through Debian's library, as a server (a tracker that the controller
// connects to, PlusServer-style) or as a client (a tracker connecting to the controller, Slicer-style).
// send() never waits for a peer: a server accepts pending connections then, a client reconnects at most
// once per reconnect period; with no peer the frame is counted as unsent.
#pragma once

#include "drivers/igtl/igtl_decoder.hpp"
#include "drivers/igtl/igtl_link.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>

namespace ema::drivers::igtl {

struct PublisherOptions {
  LinkRole role = LinkRole::kClient;
  std::string bind_address = "127.0.0.1";  ///< server: address listened on
  std::string host = "127.0.0.1";          ///< client: the controller's address
  std::uint16_t port = 18944;              ///< server: 0 lets the kernel pick
  MessageKind kind = MessageKind::kTransform;
  std::string device = "Tracker";          ///< the header's device name
  std::string element = "Robot";           ///< TDATA: the element's name
  double reconnect_period_s = 0.2;
};

struct PublisherCounters {
  std::uint64_t sent = 0;
  std::uint64_t unsent = 0;       ///< no peer connected, or the send failed
  std::uint64_t connections = 0;
};

class IgtlPublisher {
 public:
  static std::unique_ptr<IgtlPublisher> create(const PublisherOptions& options, std::string& error);
  ~IgtlPublisher();
  IgtlPublisher(const IgtlPublisher&) = delete;
  IgtlPublisher& operator=(const IgtlPublisher&) = delete;

  /// Sends a pose: position [tracker units], identity rotation, header timestamp timestamp_ns on the
  /// sender's clock (0: none). Returns false when it was not sent.
  bool send(const Eigen::Vector3d& position, std::int64_t timestamp_ns);
  /// Sends raw bytes (tests: malformed messages). Returns false when not sent.
  bool send_raw(const void* bytes, int size);
  /// Closes the current connection (tests: a tracker restarting).
  void drop_connection();
  bool connected();

  std::uint16_t port() const { return port_; }
  const PublisherCounters& counters() const { return counters_; }

 private:
  IgtlPublisher(const PublisherOptions& options, int listen_fd, std::uint16_t port);
  void ensure_peer();
  struct Impl;
  PublisherOptions options_;
  int listen_fd_;
  std::uint16_t port_;
  std::unique_ptr<Impl> impl_;
  PublisherCounters counters_;
  std::int64_t next_attempt_ns_ = 0;
};

/// A whole message packed by the library (header and body, CRC filled in), for tests and the fuzzer's
/// seeds: a TRANSFORM of the pose, a POSITION, or a TDATA with one element.
std::string pack_message(MessageKind kind, const std::string& device, const std::string& element,
                         const Eigen::Matrix4d& pose, std::int64_t timestamp_ns);

}  // namespace ema::drivers::igtl
