#include "drivers/udp/udp_position_source.hpp"

#include "drivers/clock_sync/host_clock.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <ctime>
#include <cstring>
#include <limits>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace ema::drivers::udp {
namespace {

using clock_sync::monotonic_now_ns;

// [ns] The kernel's receive time of a datagram (SO_TIMESTAMPNS, CLOCK_REALTIME) in msg's control data;
// -1 when it carries none.
std::int64_t kernel_receive_realtime_ns(msghdr& msg) {
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec ts{};
    std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
  return -1;
}

// The loop's measurement of an accepted datagram: its timestamp on the loop's clock, its axes.
// arrival_ns: when it reached this host, on CLOCK_MONOTONIC.
control::PositionMeasurement to_measurement(const PositionDatagram& dg, int axes, clock_sync::TimestampMapper& mapper,
                                            std::int64_t epoch_ns, std::int64_t arrival_ns, std::int64_t min_delay_ns,
                                            bool non_finite) {
  control::PositionMeasurement m;
  m.timestamp_ns = mapper.map(dg.timestamp_ns, arrival_ns);
  // The estimate maps a stamp to its image's instant plus the smallest image-to-arrival delay, which
  // stamps sent one way cannot tell from the offset; the part of it that is known is taken off here.
  if (mapper.mode() == clock_sync::ClockMode::kEstimated) m.timestamp_ns -= min_delay_ns;
  m.arrival_ns = arrival_ns - epoch_ns;
  for (int k = 0; k < axes; ++k) m.position_m[k] = dg.position_m[static_cast<std::size_t>(k)];
  m.sequence = dg.sequence;
  m.quality = dg.quality;
  // The loop checks the position only: where the non-finite value is the quality (or an unused axis
  // slot), the whole measurement is untrustworthy and goes over with a NaN position.
  if (non_finite && m.position_m.allFinite())
    m.position_m.head(axes).setConstant(std::numeric_limits<double>::quiet_NaN());
  return m;
}

}  // namespace

UdpPositionSource::CreateResult UdpPositionSource::create(const UdpSourceOptions& o) {
  const std::string where = o.bind_address + ":" + std::to_string(o.port);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(o.port);
  if (inet_pton(AF_INET, o.bind_address.c_str(), &addr.sin_addr) != 1)
    return {nullptr, "position source: '" + o.bind_address + "' is not an IPv4 address"};
  if (o.axes < 1 || o.axes > kDatagramMaxAxes)
    return {nullptr, "position source: axes = " + std::to_string(o.axes) + " outside 1..3"};
  if (o.allow.size() > kMaxAllowedSenders)
    return {nullptr, "position source: " + std::to_string(o.allow.size()) + " allowed senders, at most " +
                         std::to_string(kMaxAllowedSenders)};
  std::array<std::uint32_t, kMaxAllowedSenders> allow{};
  for (std::size_t i = 0; i < o.allow.size(); ++i) {
    in_addr a{};
    if (inet_pton(AF_INET, o.allow[i].c_str(), &a) != 1)
      return {nullptr, "position source: allowed sender '" + o.allow[i] + "' is not an IPv4 address"};
    allow[i] = a.s_addr;
  }
  if (o.max_datagrams_per_poll < 1)
    return {nullptr, "position source: max_datagrams_per_poll = " + std::to_string(o.max_datagrams_per_poll) +
                         ", at least 1"};
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s < 0) return {nullptr, "position source " + where + ": socket: " + std::strerror(errno)};
  // The kernel stamps each datagram's arrival (SO_TIMESTAMPNS): the pairs the clock estimate fits then
  // hold the network's delay, not also the wait for the loop's next poll (up to a period). Where the
  // option is not available (a user-mode emulator of the board, qemu-user, refuses it; Linux has it since
  // 2.6.22) the datagrams carry no stamp and poll() takes each arrival at its read, as it does for any
  // datagram without one: the clock estimate then sees the poll's wait as more delay.
  const int on = 1;
  (void)::setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  if (::bind(s, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(s);
    return {nullptr, "position source " + where + ": bind: " + std::strerror(e)};
  }
  socklen_t len = sizeof addr;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len);
  std::unique_ptr<UdpPositionSource> source(new UdpPositionSource(s, ntohs(addr.sin_port), o));
  source->allow_ = allow;
  source->allow_count_ = o.allow.size();
  return {std::move(source), {}};
}

UdpPositionSource::UdpPositionSource(int sock, std::uint16_t port, const UdpSourceOptions& o)
    : sock_(sock), port_(port), axes_(o.axes), offset_ns_(o.tracker_to_loop_offset_ns),
      mapper_(o.clock, o.tracker_to_loop_offset_ns, o.realtime_minus_monotonic_ns), key_(o.key),
      max_age_ns_(o.max_age_ns), max_per_poll_(o.max_datagrams_per_poll), min_delay_ns_(o.min_delay_ns) {}

UdpPositionSource::~UdpPositionSource() { ::close(sock_); }

bool UdpPositionSource::readable() const {
  pollfd p{sock_, POLLIN, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & POLLIN) != 0;
}

void UdpPositionSource::reject(DatagramError e) {
  if (e == DatagramError::kBadMac || e == DatagramError::kUnauthenticated) {
    ++stats_.rejected_unauthentic;
    ++(e == DatagramError::kBadMac ? counters_.bad_mac : counters_.unauthenticated);
    return;
  }
  ++stats_.rejected_malformed;
  switch (e) {
    case DatagramError::kWrongLength: ++counters_.wrong_length; break;
    case DatagramError::kWrongMagic: ++counters_.wrong_magic; break;
    case DatagramError::kWrongVersion: ++counters_.wrong_version; break;
    case DatagramError::kWrongCrc: ++counters_.wrong_crc; break;
    default: ++counters_.bad_value; break;
  }
}

bool UdpPositionSource::newer(std::uint32_t sequence) {
  if (has_last_) {
    const auto delta = static_cast<std::int32_t>(sequence - last_sequence_);
    if (delta == 0) {
      ++stats_.rejected_duplicate;
      return false;
    }
    if (delta < 0) {
      ++stats_.rejected_reordered;
      return false;
    }
  }
  has_last_ = true;
  last_sequence_ = sequence;
  return true;
}

bool UdpPositionSource::accept(const DecodedDatagram& d) {
  // The decoder reports non-finite values only after the length, magic, version, CRC and layout checks
  // passed: such a datagram is the tracker's own output, not a transport error.
  if (!d.ok() && d.error != DatagramError::kNonFinite) {
    reject(d.error);
    return false;
  }
  if (d.datagram.axes != axes_) {
    reject(DatagramError::kBadValue);
    return false;
  }
  // Older than the window before the newest accepted stamp: a recorded datagram replayed once the
  // sequence has come round to it again (docs/position-datagram.md, Replay). Judged before the sequence,
  // so that an old datagram is counted as too old, not as reordered.
  // (The difference in unsigned arithmetic is exact for stamp < newest, whatever the two are.)
  const std::int64_t stamp = d.datagram.timestamp_ns;
  const bool first = !has_last_;
  if (!first && stamp < newest_stamp_ns_ &&
      static_cast<std::uint64_t>(newest_stamp_ns_) - static_cast<std::uint64_t>(stamp) >
          static_cast<std::uint64_t>(max_age_ns_)) {
    ++counters_.too_old;
    ++stats_.rejected_too_old;
    return false;
  }
  if (!newer(d.datagram.sequence)) return false;
  if (first || stamp > newest_stamp_ns_) newest_stamp_ns_ = stamp;
  return true;
}

bool UdpPositionSource::allowed(std::uint32_t address) const {
  if (allow_count_ == 0) return true;
  for (std::size_t i = 0; i < allow_count_; ++i)
    if (allow_[i] == address) return true;
  return false;
}

std::optional<control::PositionMeasurement> UdpPositionSource::poll() {
  std::optional<control::PositionMeasurement> newest;
  bool newest_non_finite = false;
  // One byte more than a datagram, and MSG_TRUNC reporting the true size, so long datagrams are seen.
  std::array<std::uint8_t, kDatagramMacLen + 1> buf{};
  // Room for the receive timestamp (SO_TIMESTAMPNS), on the stack.
  alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timespec))> control{};
  // CLOCK_REALTIME - CLOCK_MONOTONIC, read at the first datagram of this poll: puts the kernel's
  // receive times on CLOCK_MONOTONIC (read each poll, so a step of the wall clock costs one poll).
  std::int64_t realtime_minus_monotonic_ns = 0;
  bool have_difference = false;
  int taken = 0;
  for (; taken < max_per_poll_; ++taken) {  // bounded: a flood waits for the next cycle
    sockaddr_in from{};
    iovec iov{buf.data(), buf.size()};
    msghdr msg{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.data();
    msg.msg_controllen = control.size();
    const ssize_t n = ::recvmsg(sock_, &msg, MSG_TRUNC | MSG_DONTWAIT);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++counters_.socket_errors;
      break;
    }
    ++counters_.datagrams;
    if (!allowed(from.sin_addr.s_addr)) {
      ++counters_.not_allowed;
      ++stats_.rejected_unauthentic;
      continue;
    }
    const auto size = static_cast<std::size_t>(n);
    const DecodedDatagram d =
        decode(std::span<const std::uint8_t>(buf.data(), size > buf.size() ? buf.size() : size), key_.get());
    if (!accept(d)) continue;
    const bool non_finite = d.error == DatagramError::kNonFinite;
    if (non_finite) ++stats_.rejected_non_finite;
    // A non-finite measurement is sticky for this poll: a finite one after it must not hide it from the
    // loop's finite check.
    if (newest_non_finite && !non_finite) {
      ++counters_.superseded;
      continue;
    }
    if (newest && !newest_non_finite) ++counters_.superseded;
    const std::int64_t received_rt = kernel_receive_realtime_ns(msg);
    std::int64_t arrival_ns = 0;
    if (received_rt < 0) {
      arrival_ns = monotonic_now_ns();
    } else {
      if (!have_difference) {
        realtime_minus_monotonic_ns = clock_sync::realtime_minus_monotonic_ns();
        have_difference = true;
      }
      arrival_ns = received_rt - realtime_minus_monotonic_ns;
    }
    newest = to_measurement(d.datagram, axes_, mapper_, offset_ns_, arrival_ns, min_delay_ns_, non_finite);
    newest_non_finite = non_finite;
  }
  if (taken == max_per_poll_) ++counters_.capped_polls;
  if (newest && !newest_non_finite) ++stats_.received;
  return newest;
}

}  // namespace ema::drivers::udp
