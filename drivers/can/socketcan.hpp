// A SocketCAN CAN_RAW socket on one named interface: non-blocking, filtered, with error frames, kernel
// receive timestamps and kernel drop counts. Not copyable; movable.
#pragma once

#include "drivers/can/bus_event.hpp"
#include "drivers/can/frame.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ema::drivers::can {

/// Accept identifiers with (id & mask) == (filter.id & mask).
struct IdFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FF;
};

struct CanSocketOptions {
  std::string interface_name = "can0";
  bool fd = false;                  ///< enable CAN_RAW_FD_FRAMES (the interface must be FD-capable)
  std::vector<IdFilter> filters;    ///< empty: receive every identifier
  int rx_buffer_bytes = 1 << 20;    ///< [bytes] SO_RCVBUF request
};

enum class SendStatus : std::uint8_t {
  kOk,
  kQueueFull,      ///< ENOBUFS / EAGAIN: the interface queue is full, frame dropped
  kInterfaceDown,  ///< ENETDOWN / ENODEV / ENXIO: interface down or gone
  kError,          ///< anything else (errno kept in last_errno())
};

enum class RecvStatus : std::uint8_t {
  kFrame,          ///< a data frame of the protocol's kind (standard identifier) is in Received::frame
  kBusEvent,       ///< an error frame, decoded into Received::bus_event
  kForeignFrame,   ///< an extended or remote frame: not part of the protocol (frame: its id and length)
  kEmpty,          ///< nothing to read
  kInterfaceDown,  ///< interface went down or was removed
  kError,
};

struct Received {
  Frame frame;
  BusEvent bus_event;
  std::int64_t kernel_timestamp_ns = 0;  ///< [ns] SO_TIMESTAMPNS receive time, CLOCK_REALTIME
  bool extended_id = false;              ///< a foreign frame's 29-bit identifier (frame.id holds it)
};

struct SocketCounters {
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_queue_full = 0;   ///< ENOBUFS or EAGAIN on write (never waited on)
  std::uint64_t tx_errors = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t rx_error_frames = 0;
  std::uint32_t rx_kernel_dropped = 0;  ///< SO_RXQ_OVFL: frames the kernel dropped at a full buffer
};

/// Decodes a SocketCAN error frame (CAN_ERR_FLAG set in can_id) into bus state changes. Pure.
BusEvent decode_error_frame(std::uint32_t can_id, const std::uint8_t (&data)[8]);

class CanSocket final {
 public:
  struct OpenResult;

  /// Opens, configures and binds the socket. Start-up only (allocates). The error names the interface
  /// and the failing step: missing interface, interface down, no CAN FD on it, no CAN in the kernel.
  static OpenResult open(const CanSocketOptions& options);

  CanSocket(CanSocket&& other) noexcept;
  CanSocket& operator=(CanSocket&& other) noexcept;
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;
  ~CanSocket();

  /// Writes one frame without blocking. Called from the real-time thread; does not allocate.
  SendStatus send(const Frame& f);

  /// Reads at most one frame without blocking. Called from the real-time thread; does not allocate.
  RecvStatus receive(Received& out);

  /// True when the interface is administratively up (SIOCGIFFLAGS; non-blocking).
  bool interface_up() const;

  const std::string& interface_name() const { return name_; }
  bool fd() const { return fd_frames_; }
  int rx_buffer_bytes() const { return rx_buffer_bytes_; }  ///< SO_RCVBUF as read back from the kernel
  int last_errno() const { return last_errno_; }
  const SocketCounters& counters() const { return counters_; }
  int native_handle() const { return sock_; }

 private:
  CanSocket(int sock, std::string name, bool fd_frames, int rx_buffer_bytes);
  /// Everything open() does after creating the socket, in order: looks up the interface, checks it is
  /// up, enables CAN FD, sets the filters, the receive buffer and the receive metadata, and binds.
  /// Empty on success; otherwise the error, naming the interface (as `where`) and the step.
  std::string configure(const CanSocketOptions& options, const std::string& where);

  int sock_ = -1;
  std::string name_;
  bool fd_frames_ = false;
  int rx_buffer_bytes_ = 0;
  int last_errno_ = 0;
  SocketCounters counters_{};
  alignas(8) unsigned char control_[128]{};  // recvmsg ancillary data: timestamp + drop count
};

struct CanSocket::OpenResult {
  std::optional<CanSocket> socket;
  std::string error;  ///< empty on success
};

}  // namespace ema::drivers::can
