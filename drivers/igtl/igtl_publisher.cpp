#include "drivers/igtl/igtl_publisher.hpp"

#include <igtlClientSocket.h>
#include <igtlPositionMessage.h>
#include <igtlTrackingDataMessage.h>
#include <igtlTransformMessage.h>

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ema::drivers::igtl {
namespace {

class PeerSocket : public ::igtl::ClientSocket {
 public:
  typedef PeerSocket Self;
  typedef ::igtl::SmartPointer<Self> Pointer;
  igtlTypeMacro(PeerSocket, ::igtl::ClientSocket);
  igtlNewMacro(PeerSocket);
  void adopt(int fd) { m_SocketDescriptor = fd; }
  int fd() const { return m_SocketDescriptor; }

 protected:
  PeerSocket() = default;
  ~PeerSocket() override = default;
};

void to_igtl(const Eigen::Matrix4d& pose, ::igtl::Matrix4x4& m) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[i][j] = static_cast<float>(pose(i, j));
}

void stamp(::igtl::MessageBase& msg, std::int64_t timestamp_ns) {
  // The library leaves an unset timestamp uninitialised: 0 (OpenIGTLink's "no timestamp") is set too.
  if (timestamp_ns == 0) {
    msg.SetTimeStamp(0U, 0U);
    return;
  }
  // 32.32 fixed point: whole seconds, and the nanoseconds as a fraction of 2^32.
  const auto sec = static_cast<unsigned int>(timestamp_ns / 1'000'000'000);
  const auto ns = static_cast<std::uint64_t>(timestamp_ns % 1'000'000'000);
  const auto frac = static_cast<unsigned int>(((ns << 32) + 500'000'000ULL) / 1'000'000'000ULL);
  msg.SetTimeStamp(sec, frac);
}

}  // namespace

struct IgtlPublisher::Impl {
  PeerSocket::Pointer socket;
  ::igtl::TransformMessage::Pointer transform = ::igtl::TransformMessage::New();
  ::igtl::PositionMessage::Pointer position = ::igtl::PositionMessage::New();
  ::igtl::TrackingDataMessage::Pointer tdata = ::igtl::TrackingDataMessage::New();
  ::igtl::TrackingDataElement::Pointer element = ::igtl::TrackingDataElement::New();
  void close() {
    if (socket) socket->CloseSocket();
    socket = nullptr;
  }
  void adopt(int fd) {
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    socket = PeerSocket::New();
    socket->adopt(fd);
    socket->SetSendTimeout(50);
  }
};

std::string pack_message(MessageKind kind, const std::string& device, const std::string& element,
                         const Eigen::Matrix4d& pose, std::int64_t timestamp_ns) {
  ::igtl::Matrix4x4 m;
  to_igtl(pose, m);
  ::igtl::MessageBase::Pointer msg;
  switch (kind) {
    case MessageKind::kTransform: {
      auto t = ::igtl::TransformMessage::New();
      t->SetMatrix(m);
      msg = t;
      break;
    }
    case MessageKind::kPosition: {
      auto p = ::igtl::PositionMessage::New();
      // The full layout, position and quaternion (28 bytes): packing POSITION_ONLY overruns the library's
      // 12-byte buffer in 1.11 (it writes the quaternion anyway).
      p->SetPackType(::igtl::PositionMessage::ALL);
      p->SetPosition(m[0][3], m[1][3], m[2][3]);
      p->SetQuaternion(0.0F, 0.0F, 0.0F, 1.0F);
      msg = p;
      break;
    }
    case MessageKind::kTrackingData: {
      auto t = ::igtl::TrackingDataMessage::New();
      auto e = ::igtl::TrackingDataElement::New();
      e->SetName(element.c_str());
      e->SetType(::igtl::TrackingDataElement::TYPE_3D);
      e->SetMatrix(m);
      t->AddTrackingDataElement(e);
      msg = t;
      break;
    }
  }
  if (msg.IsNull()) return {};  // every kind is handled above; the guard makes that visible
  msg->SetDeviceName(device.c_str());
  stamp(*msg, timestamp_ns);
  msg->Pack();
  return std::string(static_cast<const char*>(msg->GetPackPointer()), static_cast<std::size_t>(msg->GetPackSize()));
}

std::unique_ptr<IgtlPublisher> IgtlPublisher::create(const PublisherOptions& o, std::string& error) {
  int fd = -1;
  std::uint16_t port = o.port;
  if (o.role == LinkRole::kServer) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(o.port);
    if (::inet_pton(AF_INET, o.bind_address.c_str(), &addr.sin_addr) != 1) {
      error = "openigtlink publisher: '" + o.bind_address + "' is not an IPv4 address";
      return nullptr;
    }
    fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0) {
      error = "openigtlink publisher " + o.bind_address + ":" + std::to_string(o.port) + ": bind: " + std::strerror(errno);
      if (fd >= 0) ::close(fd);
      return nullptr;
    }
    socklen_t len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    port = ntohs(addr.sin_port);
  } else {
    in_addr a{};
    if (::inet_pton(AF_INET, o.host.c_str(), &a) != 1) {
      error = "openigtlink publisher: '" + o.host + "' is not an IPv4 address";
      return nullptr;
    }
  }
  return std::unique_ptr<IgtlPublisher>(new IgtlPublisher(o, fd, port));
}

IgtlPublisher::IgtlPublisher(const PublisherOptions& o, int listen_fd, std::uint16_t port)
    : options_(o), listen_fd_(listen_fd), port_(port), impl_(std::make_unique<Impl>()) {
  impl_->transform->SetDeviceName(o.device.c_str());
  impl_->position->SetDeviceName(o.device.c_str());
  impl_->position->SetPackType(::igtl::PositionMessage::ALL);  // see pack_message
  impl_->position->SetQuaternion(0.0F, 0.0F, 0.0F, 1.0F);
  impl_->tdata->SetDeviceName(o.device.c_str());
  impl_->element->SetName(o.element.c_str());
  impl_->element->SetType(::igtl::TrackingDataElement::TYPE_3D);
  impl_->tdata->AddTrackingDataElement(impl_->element);
}

IgtlPublisher::~IgtlPublisher() {
  impl_->close();
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void IgtlPublisher::drop_connection() { impl_->close(); }

void IgtlPublisher::ensure_peer() {
  if (options_.role == LinkRole::kServer) {
    // A newer connection replaces the current one (the controller restarted).
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd >= 0) {
      impl_->close();
      impl_->adopt(fd);
      ++counters_.connections;
    }
    return;
  }
  if (impl_->socket) return;
  const std::int64_t now = monotonic_ns();
  if (now < next_attempt_ns_) return;
  next_attempt_ns_ = now + static_cast<std::int64_t>(options_.reconnect_period_s * 1e9);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(options_.port);
  ::inet_pton(AF_INET, options_.host.c_str(), &addr.sin_addr);
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return;
  bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  if (!ok && errno == EINPROGRESS) {
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 20) > 0) {
      int err = 0;
      socklen_t len = sizeof err;
      ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      ok = err == 0;
    }
  }
  if (!ok) {
    ::close(fd);
    return;
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  impl_->adopt(fd);
  ++counters_.connections;
}

bool IgtlPublisher::connected() {
  ensure_peer();
  return impl_->socket != nullptr;
}

bool IgtlPublisher::send_raw(const void* bytes, int size) {
  ensure_peer();
  if (!impl_->socket || impl_->socket->Send(bytes, size) != 1) {
    impl_->close();
    ++counters_.unsent;
    return false;
  }
  ++counters_.sent;
  return true;
}

bool IgtlPublisher::send(const Eigen::Vector3d& position, std::int64_t timestamp_ns) {
  ::igtl::Matrix4x4 m;
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.topRightCorner<3, 1>() = position;
  to_igtl(pose, m);
  ::igtl::MessageBase* msg = nullptr;
  switch (options_.kind) {
    case MessageKind::kTransform:
      impl_->transform->SetMatrix(m);
      msg = impl_->transform.GetPointer();
      break;
    case MessageKind::kPosition:
      impl_->position->SetPosition(m[0][3], m[1][3], m[2][3]);
      msg = impl_->position.GetPointer();
      break;
    case MessageKind::kTrackingData:
      impl_->element->SetMatrix(m);
      msg = impl_->tdata.GetPointer();
      break;
  }
  if (msg == nullptr) return false;  // every kind is handled above; the guard makes that visible
  stamp(*msg, timestamp_ns);
  msg->Pack();
  return send_raw(msg->GetPackPointer(), msg->GetPackSize());
}

}  // namespace ema::drivers::igtl
