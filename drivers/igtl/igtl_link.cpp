#include "drivers/igtl/igtl_link.hpp"

#include "drivers/clock_sync/host_clock.hpp"

#include <igtlClientSocket.h>
#include <igtlTrackingDataMessage.h>

#include <arpa/inet.h>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ema::drivers::igtl {
namespace {

constexpr int kReceiveTimeoutMs = 100;       // how often a blocked receive looks at stop
constexpr std::int64_t kMessageDeadlineNs = 2'000'000'000;  // a message begun must finish within this

/// The library's socket over a descriptor this file opened (accepted, or connected without blocking),
/// so that binding to one address and refusing peers stay in our hands and the rest in the library's.
class LinkSocket : public ::igtl::ClientSocket {
 public:
  typedef LinkSocket Self;
  typedef ::igtl::SmartPointer<Self> Pointer;
  igtlTypeMacro(LinkSocket, ::igtl::ClientSocket);
  igtlNewMacro(LinkSocket);
  void adopt(int fd) { m_SocketDescriptor = fd; }
  int fd() const { return m_SocketDescriptor; }

 protected:
  LinkSocket() = default;
  ~LinkSocket() override = default;
};

/// STT_<type>: the start-of-stream request, laid out as STT_TDATA (resolution [ms], coordinate name).
class StartStreamMessage : public ::igtl::StartTrackingDataMessage {
 public:
  typedef StartStreamMessage Self;
  typedef ::igtl::SmartPointer<Self> Pointer;
  igtlTypeMacro(StartStreamMessage, ::igtl::StartTrackingDataMessage);
  igtlNewMacro(StartStreamMessage);
  void set_type(const std::string& type) { m_DefaultBodyType = "STT_" + type; }

 protected:
  StartStreamMessage() = default;
  ~StartStreamMessage() override = default;
};

enum class Read : std::uint8_t { kOk, kIdle, kClosed };

void set_nodelay(int fd) {
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

}  // namespace

std::int64_t monotonic_ns() { return clock_sync::monotonic_now_ns(); }

struct IgtlLink::Conn {
  LinkSocket::Pointer socket = LinkSocket::New();
  std::string peer;
  ~Conn() {
    if (socket->fd() >= 0) socket->CloseSocket();
  }
};

namespace {

/// Reads n bytes: kIdle when nothing came within the receive timeout and allow_idle, kClosed on end of
/// stream, error, stop or a message that stalls past the deadline.
Read read_exact(::igtl::Socket& s, std::uint8_t* buf, std::size_t n, bool allow_idle, const std::atomic<bool>& stop) {
  std::size_t got = 0;
  const std::int64_t deadline = monotonic_ns() + kMessageDeadlineNs;
  while (got < n) {
    if (stop.load()) return Read::kClosed;
    const int r = s.Receive(buf + got, static_cast<int>(n - got), 0);
    if (r == 0) return Read::kClosed;
    if (r < 0) {
      if (got == 0 && allow_idle) return Read::kIdle;
      if (monotonic_ns() > deadline) return Read::kClosed;
      continue;
    }
    got += static_cast<std::size_t>(r);
  }
  return Read::kOk;
}

bool parse_ipv4(const std::string& text, std::uint32_t& out) {
  in_addr a{};
  if (::inet_pton(AF_INET, text.c_str(), &a) != 1) return false;
  out = a.s_addr;
  return true;
}

}  // namespace

std::unique_ptr<IgtlLink> IgtlLink::create(const LinkOptions& o, IgtlDecoder& decoder, std::string& error) {
  std::vector<std::uint32_t> allowed;
  for (const std::string& p : o.allowed_peers) {
    std::uint32_t a = 0;
    if (!parse_ipv4(p, a)) {
      error = "openigtlink: allowed peer '" + p + "' is not an IPv4 address";
      return nullptr;
    }
    allowed.push_back(a);
  }
  int fd = -1;
  std::uint16_t port = o.port;
  if (o.role == LinkRole::kServer) {
    const std::string where = o.bind_address + ":" + std::to_string(o.port);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(o.port);
    if (!parse_ipv4(o.bind_address, addr.sin_addr.s_addr)) {
      error = "openigtlink: bind address '" + o.bind_address + "' is not an IPv4 address";
      return nullptr;
    }
    fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      error = "openigtlink server " + where + ": socket: " + std::strerror(errno);
      return nullptr;
    }
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0) {
      error = "openigtlink server " + where + ": bind: " + std::strerror(errno);
      ::close(fd);
      return nullptr;
    }
    socklen_t len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    port = ntohs(addr.sin_port);
  } else {
    std::uint32_t a = 0;
    if (!parse_ipv4(o.host, a)) {
      error = "openigtlink: server host '" + o.host + "' is not an IPv4 address";
      return nullptr;
    }
  }
  std::unique_ptr<IgtlLink> link(new IgtlLink(o, decoder, fd, port));
  link->allowed_ = std::move(allowed);
  return link;
}

IgtlLink::IgtlLink(const LinkOptions& options, IgtlDecoder& decoder, int listen_fd, std::uint16_t port)
    : options_(options), decoder_(decoder), listen_fd_(listen_fd), port_(port) {
  body_.reserve(kMaxBodyBytes);
}

IgtlLink::~IgtlLink() {
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

bool IgtlLink::accept_one(std::unique_ptr<Conn>& conn) {
  pollfd p{listen_fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) <= 0 || (p.revents & POLLIN) == 0) return false;
  sockaddr_in peer{};
  socklen_t len = sizeof peer;
  const int fd = ::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&peer), &len, SOCK_CLOEXEC);
  if (fd < 0) return false;
  bool allowed = false;
  for (const std::uint32_t a : allowed_) allowed = allowed || a == peer.sin_addr.s_addr;
  if (!allowed) {
    // OpenIGTLink has no authentication: an address off the list is closed before a byte is read.
    ::close(fd);
    counters_.peers_refused.fetch_add(1);
    return false;
  }
  if (conn) counters_.disconnects.fetch_add(1);  // the newer connection of an allowed tracker wins
  conn = std::make_unique<Conn>();
  conn->socket->adopt(fd);
  conn->socket->SetReceiveTimeout(kReceiveTimeoutMs);
  set_nodelay(fd);
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &peer.sin_addr, text, sizeof text);
  conn->peer = text;
  counters_.connections.fetch_add(1);
  counters_.connected.store(true);
  return true;
}

std::unique_ptr<IgtlLink::Conn> IgtlLink::connect_client(const std::atomic<bool>& stop) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(options_.port);
  parse_ipv4(options_.host, addr.sin_addr.s_addr);
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return nullptr;
  // Non-blocking connect, waited for in slices, so that stop is seen while a host does not answer.
  bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  if (!ok && errno == EINPROGRESS) {
    for (int i = 0; i < 10 && !stop.load(); ++i) {
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, kReceiveTimeoutMs) > 0) {
        int err = 0;
        socklen_t len = sizeof err;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
        ok = err == 0;
        break;
      }
    }
  }
  if (!ok) {
    ::close(fd);
    return nullptr;
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  set_nodelay(fd);
  auto conn = std::make_unique<Conn>();
  conn->socket->adopt(fd);
  conn->socket->SetReceiveTimeout(kReceiveTimeoutMs);
  conn->peer = options_.host;
  // Ask for the stream at the configured rate, as PlusServer expects (a server that streams unasked
  // ignores it).
  StartStreamMessage::Pointer stt = StartStreamMessage::New();
  stt->set_type(options_.stream_type);
  stt->SetDeviceName("ema-controller");
  stt->SetResolution(static_cast<igtlInt32>(std::lround(1000.0 / options_.stream_rate_hz)));
  stt->Pack();
  conn->socket->Send(stt->GetPackPointer(), stt->GetPackSize());
  return conn;
}

bool IgtlLink::read_message(Conn& c, const std::atomic<bool>& stop, const MessageSink& sink) {
  std::array<std::uint8_t, kHeaderBytes> header{};
  const Read r = read_exact(*c.socket, header.data(), header.size(), true, stop);
  if (r == Read::kIdle) return true;
  if (r == Read::kClosed) return false;
  const HeaderCheck h = decoder_.check_header(header);
  if (h.error == IgtlError::kTooLarge) {
    sink(h, {}, monotonic_ns());
    return false;  // the framing is lost with it
  }
  body_.resize(static_cast<std::size_t>(h.body_bytes));
  if (!body_.empty() && read_exact(*c.socket, body_.data(), body_.size(), false, stop) != Read::kOk) return false;
  sink(h, body_, monotonic_ns());
  return true;
}

void IgtlLink::run(const std::atomic<bool>& stop, const MessageSink& sink) {
  std::unique_ptr<Conn> conn;
  while (!stop.load()) {
    if (options_.role == LinkRole::kServer) {
      if (!conn) {
        pollfd p{listen_fd_, POLLIN, 0};
        if (::poll(&p, 1, kReceiveTimeoutMs) <= 0) continue;
      }
      accept_one(conn);
      if (!conn) continue;
    } else if (!conn) {
      conn = connect_client(stop);
      if (!conn) {
        counters_.connect_failures.fetch_add(1);
        // Wait the reconnect period in slices, watching stop.
        const std::int64_t until = monotonic_ns() + static_cast<std::int64_t>(options_.reconnect_period_s * 1e9);
        while (!stop.load() && monotonic_ns() < until) ::poll(nullptr, 0, 10);
        continue;
      }
      counters_.connections.fetch_add(1);
      counters_.connected.store(true);
    }
    if (!read_message(*conn, stop, sink)) {
      conn.reset();
      counters_.connected.store(false);
      if (!stop.load()) counters_.disconnects.fetch_add(1);
      if (options_.role == LinkRole::kClient) {
        const std::int64_t until = monotonic_ns() + static_cast<std::int64_t>(options_.reconnect_period_s * 1e9);
        while (!stop.load() && monotonic_ns() < until) ::poll(nullptr, 0, 10);
      }
    }
  }
}

}  // namespace ema::drivers::igtl
