#include "drivers/can/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

namespace ema::drivers::can {

namespace {

std::string errno_text(int e) { return std::string(std::strerror(e)); }

bool is_down_errno(int e) { return e == ENETDOWN || e == ENODEV || e == ENXIO; }

// The interface request for an ioctl on name.
bool fill_ifreq(ifreq& ifr, const std::string& name) {
  std::memset(&ifr, 0, sizeof ifr);
  if (name.size() >= sizeof ifr.ifr_name) return false;
  std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
  return true;
}

// "<where>: <step> (<errno text>)": the error of a failed set-up step.
std::string step_error(const std::string& where, const char* step, int e) {
  return where + ": " + step + " (" + errno_text(e) + ")";
}

// The index of interface name into ifindex; otherwise the error (name too long, no such interface).
std::string look_up_index(int s, const std::string& name, const std::string& where, int& ifindex) {
  ifreq ifr{};
  if (!fill_ifreq(ifr, name)) return where + ": name longer than " + std::to_string(IFNAMSIZ - 1) + " characters";
  if (::ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
    if (errno == ENODEV) {
      return where + " does not exist (create it, e.g. 'ip link add dev " + name +
             " type vcan', or fix the configured name)";
    }
    return step_error(where, "cannot look up the interface index", errno);
  }
  ifindex = ifr.ifr_ifindex;
  return {};
}

// CAN FD frames on the socket, after checking that the interface carries them; otherwise the error.
std::string enable_fd_frames(int s, const std::string& name, const std::string& where) {
  ifreq ifr{};
  if (!fill_ifreq(ifr, name) || ::ioctl(s, SIOCGIFMTU, &ifr) < 0) {
    return step_error(where, "cannot read the MTU", errno);
  }
  if (ifr.ifr_mtu != static_cast<int>(CANFD_MTU)) {
    return where + " is not CAN FD capable (MTU " + std::to_string(ifr.ifr_mtu) + ", CAN FD needs " +
           std::to_string(CANFD_MTU) + ")";
  }
  const int on = 1;
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
    return step_error(where, "cannot enable CAN_RAW_FD_FRAMES", errno);
  }
  return {};
}

// The identifier filters (standard data frames only); otherwise the error.
std::string set_id_filters(int s, const std::vector<IdFilter>& ids, const std::string& where) {
  std::vector<can_filter> filters;
  for (const IdFilter& f : ids) {
    // Standard data frames only: EFF and RTR bits are part of the compared mask.
    filters.push_back({f.id & CAN_SFF_MASK, (f.mask & CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
    return step_error(where, "cannot set CAN_RAW_FILTER", errno);
  }
  return {};
}

// The error frames the socket is to deliver; otherwise the error.
std::string set_error_filter(int s, const std::string& where) {
  // Error frames are delivered only when asked for: controller state, bus-off, restart, TX timeout.
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    return step_error(where, "cannot set CAN_RAW_ERR_FILTER", errno);
  }
  return {};
}

// Asks for a receive buffer of `bytes` and reads back into granted what the kernel gave; otherwise the error.
std::string set_receive_buffer(int s, int bytes, const std::string& where, int& granted) {
  // SO_RCVBUFFORCE passes the rmem_max cap when privileged; otherwise the kernel clamps SO_RCVBUF.
  if (::setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) < 0 &&
      ::setsockopt(s, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes) < 0) {
    return step_error(where, "cannot set SO_RCVBUF", errno);
  }
  socklen_t len = sizeof granted;
  if (::getsockopt(s, SOL_SOCKET, SO_RCVBUF, &granted, &len) < 0) {
    return step_error(where, "cannot read SO_RCVBUF", errno);
  }
  return {};
}

// Kernel receive timestamps and drop counts with every frame; otherwise the error.
std::string enable_receive_metadata(int s, const std::string& where) {
  const int on = 1;
  if (::setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) {
    return step_error(where, "cannot enable SO_TIMESTAMPNS", errno);
  }
  if (::setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    return step_error(where, "cannot enable SO_RXQ_OVFL", errno);
  }
  return {};
}

// Binds the socket to the interface of index ifindex; otherwise the error.
std::string bind_to(int s, int ifindex, const std::string& where) {
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    return step_error(where, "cannot bind", errno);
  }
  return {};
}

}  // namespace

BusEvent decode_error_frame(std::uint32_t can_id, const std::uint8_t (&data)[8]) {
  BusEvent e;
  e.bus_off = (can_id & CAN_ERR_BUSOFF) != 0;
  e.restarted = (can_id & CAN_ERR_RESTARTED) != 0;
  e.tx_timeout = (can_id & CAN_ERR_TX_TIMEOUT) != 0;
  if ((can_id & CAN_ERR_CRTL) != 0) {
    const std::uint8_t c = data[1];
    e.error_passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    e.error_warning = (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    e.back_to_active = (c & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  if ((can_id & CAN_ERR_CNT) != 0) {
    e.tx_error_count = data[6];
    e.rx_error_count = data[7];
  }
  return e;
}

CanSocket::OpenResult CanSocket::open(const CanSocketOptions& o) {
  OpenResult r;
  const std::string where = "CAN interface '" + o.interface_name + "'";
  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    r.error = where + ": cannot create a CAN_RAW socket (" + errno_text(errno) +
              "; is the kernel built with CAN support and can-raw loaded?)";
    return r;
  }
  CanSocket sock(s, o.interface_name, o.fd, 0);  // closes s when configure() fails
  r.error = sock.configure(o, where);
  if (r.error.empty()) r.socket.emplace(std::move(sock));
  return r;
}

std::string CanSocket::configure(const CanSocketOptions& o, const std::string& where) {
  int ifindex = 0;
  if (std::string e = look_up_index(sock_, o.interface_name, where, ifindex); !e.empty()) return e;
  if (!interface_up()) return where + " is down (ip link set " + o.interface_name + " up)";
  if (o.fd) {
    if (std::string e = enable_fd_frames(sock_, o.interface_name, where); !e.empty()) return e;
  }
  if (!o.filters.empty()) {
    if (std::string e = set_id_filters(sock_, o.filters, where); !e.empty()) return e;
  }
  if (std::string e = set_error_filter(sock_, where); !e.empty()) return e;
  int granted = 0;
  if (std::string e = set_receive_buffer(sock_, o.rx_buffer_bytes, where, granted); !e.empty()) return e;
  rx_buffer_bytes_ = granted;
  if (std::string e = enable_receive_metadata(sock_, where); !e.empty()) return e;
  return bind_to(sock_, ifindex, where);
}

CanSocket::CanSocket(int sock, std::string name, bool fd_frames, int rx_buffer_bytes)
    : sock_(sock), name_(std::move(name)), fd_frames_(fd_frames), rx_buffer_bytes_(rx_buffer_bytes) {}

CanSocket::CanSocket(CanSocket&& other) noexcept
    : sock_(std::exchange(other.sock_, -1)),
      name_(std::move(other.name_)),
      fd_frames_(other.fd_frames_),
      rx_buffer_bytes_(other.rx_buffer_bytes_),
      last_errno_(other.last_errno_),
      counters_(other.counters_) {}

CanSocket& CanSocket::operator=(CanSocket&& other) noexcept {
  if (this != &other) {
    if (sock_ >= 0) ::close(sock_);
    sock_ = std::exchange(other.sock_, -1);
    name_ = std::move(other.name_);
    fd_frames_ = other.fd_frames_;
    rx_buffer_bytes_ = other.rx_buffer_bytes_;
    last_errno_ = other.last_errno_;
    counters_ = other.counters_;
  }
  return *this;
}

CanSocket::~CanSocket() {
  if (sock_ >= 0) ::close(sock_);
}

bool CanSocket::interface_up() const {
  ifreq ifr{};
  if (!fill_ifreq(ifr, name_) || ::ioctl(sock_, SIOCGIFFLAGS, &ifr) < 0) return false;
  return (ifr.ifr_flags & IFF_UP) != 0;
}

SendStatus CanSocket::send(const Frame& f) {
  ssize_t n = 0;
  std::size_t want = 0;
  if (f.fd) {
    if (!fd_frames_ || f.len > CANFD_MAX_DLEN) {
      ++counters_.tx_errors;
      last_errno_ = EINVAL;
      return SendStatus::kError;
    }
    canfd_frame out{};
    out.can_id = f.id & CAN_SFF_MASK;
    out.len = f.len;
    out.flags = CANFD_BRS;
    std::memcpy(out.data, f.data.data(), f.len);
    want = CANFD_MTU;
    n = ::write(sock_, &out, want);
  } else {
    if (f.len > CAN_MAX_DLEN) {
      ++counters_.tx_errors;
      last_errno_ = EINVAL;
      return SendStatus::kError;
    }
    can_frame out{};
    out.can_id = f.id & CAN_SFF_MASK;
    out.len = f.len;
    std::memcpy(out.data, f.data.data(), f.len);
    want = CAN_MTU;
    n = ::write(sock_, &out, want);
  }
  if (n == static_cast<ssize_t>(want)) {
    ++counters_.tx_frames;
    return SendStatus::kOk;
  }
  last_errno_ = n < 0 ? errno : EIO;
  if (last_errno_ == ENOBUFS || last_errno_ == EAGAIN || last_errno_ == EWOULDBLOCK) {
    ++counters_.tx_queue_full;
    return SendStatus::kQueueFull;
  }
  ++counters_.tx_errors;
  return is_down_errno(last_errno_) ? SendStatus::kInterfaceDown : SendStatus::kError;
}

RecvStatus CanSocket::receive(Received& out) {
  canfd_frame in{};
  iovec iov{&in, sizeof in};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control_;
  msg.msg_controllen = sizeof control_;
  const ssize_t n = ::recvmsg(sock_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    last_errno_ = errno;
    if (last_errno_ == EAGAIN || last_errno_ == EWOULDBLOCK) return RecvStatus::kEmpty;
    return is_down_errno(last_errno_) ? RecvStatus::kInterfaceDown : RecvStatus::kError;
  }
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      out.kernel_timestamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&counters_.rx_kernel_dropped, CMSG_DATA(c), sizeof counters_.rx_kernel_dropped);
    }
  }
  const bool fd_frame = n == static_cast<ssize_t>(CANFD_MTU);
  if (!fd_frame && n != static_cast<ssize_t>(CAN_MTU)) {
    last_errno_ = EIO;
    return RecvStatus::kError;
  }
  if ((in.can_id & CAN_ERR_FLAG) != 0) {
    ++counters_.rx_error_frames;
    std::uint8_t data[8] = {};
    std::memcpy(data, in.data, sizeof data);
    out.bus_event = decode_error_frame(in.can_id & CAN_ERR_MASK, data);
    return RecvStatus::kBusEvent;
  }
  ++counters_.rx_frames;
  // A foreign frame keeps its identifier and length too (the bus load counts it); a remote frame carries
  // no data on the bus.
  out.extended_id = (in.can_id & CAN_EFF_FLAG) != 0;
  const bool remote = (in.can_id & CAN_RTR_FLAG) != 0;
  out.frame.id = in.can_id & (out.extended_id ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.frame.fd = fd_frame;
  out.frame.len = remote ? 0
                         : static_cast<std::uint8_t>(in.len > (fd_frame ? CANFD_MAX_DLEN : CAN_MAX_DLEN)
                                                         ? (fd_frame ? CANFD_MAX_DLEN : CAN_MAX_DLEN)
                                                         : in.len);
  out.frame.data = {};
  std::memcpy(out.frame.data.data(), in.data, out.frame.len);
  return out.extended_id || remote ? RecvStatus::kForeignFrame : RecvStatus::kFrame;
}

}  // namespace ema::drivers::can
