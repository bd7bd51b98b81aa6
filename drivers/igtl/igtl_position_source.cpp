#include "drivers/igtl/igtl_position_source.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ema::drivers::igtl {

IgtlPositionSource::CreateResult IgtlPositionSource::create(const IgtlSourceOptions& o) {
  if (o.axes < 1 || o.axes > 3) return {nullptr, "openigtlink source: axes = " + std::to_string(o.axes) + " outside 1..3"};
  if (!(o.max_message_rate_hz > 0.0)) return {nullptr, "openigtlink source: max_message_rate_hz must be positive"};
  std::unique_ptr<IgtlPositionSource> s(new IgtlPositionSource(o));
  std::string error;
  LinkOptions link = o.link;
  link.stream_type = type_name(o.decoder.kind);  // a client asks for the type it decodes: STT_TDATA, ...
  s->link_ = IgtlLink::create(link, s->decoder_, error);
  if (!s->link_) return {nullptr, error};
  s->thread_ = std::thread([p = s.get()] {
    p->link_->run(p->stop_, [p](const HeaderCheck& h, std::span<const std::uint8_t> body, std::int64_t arrival_ns) {
      p->on_message(h, body, arrival_ns);
    });
  });
  return {std::move(s), {}};
}

IgtlPositionSource::IgtlPositionSource(const IgtlSourceOptions& o)
    : options_(o), decoder_(o.decoder),
      mapper_(o.clock, o.loop_epoch_ns, o.realtime_minus_monotonic_ns, o.sync) {
  tokens_ = std::max(1.0, 0.1 * o.max_message_rate_hz);
}

IgtlPositionSource::~IgtlPositionSource() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

bool IgtlPositionSource::admit(std::int64_t now_ns) {
  const double burst = std::max(1.0, 0.1 * options_.max_message_rate_hz);
  if (tokens_at_ns_ != 0)
    tokens_ = std::min(burst, tokens_ + static_cast<double>(now_ns - tokens_at_ns_) * 1e-9 * options_.max_message_rate_hz);
  tokens_at_ns_ = now_ns;
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

// The receiver thread: every message the link read, its header checked.
void IgtlPositionSource::on_message(const HeaderCheck& h, std::span<const std::uint8_t> body, std::int64_t arrival_ns) {
  counters_.messages.fetch_add(1);
  if (!admit(arrival_ns)) {
    counters_.flood.fetch_add(1);
    return;
  }
  DecodedMessage d;
  d.error = h.error;
  if (h.error == IgtlError::kNone) d = decoder_.decode_body(body);
  switch (d.error) {
    case IgtlError::kNone: break;
    case IgtlError::kNonFinite: counters_.non_finite.fetch_add(1); break;
    case IgtlError::kWrongVersion: counters_.wrong_version.fetch_add(1); return;
    case IgtlError::kWrongType: counters_.wrong_type.fetch_add(1); return;
    case IgtlError::kWrongDevice: counters_.wrong_device.fetch_add(1); return;
    case IgtlError::kWrongBodySize:
    case IgtlError::kTooLarge: counters_.wrong_body_size.fetch_add(1); return;
    case IgtlError::kWrongCrc: counters_.wrong_crc.fetch_add(1); return;
    case IgtlError::kNoElement: counters_.no_element.fetch_add(1); return;
    case IgtlError::kNonRigid: counters_.non_rigid.fetch_add(1); return;
  }
  Slot s;
  s.non_finite = d.error == IgtlError::kNonFinite;
  const Eigen::Vector3d p = options_.frame.apply(d.pose.position);
  for (int k = 0; k < options_.axes; ++k) s.m.position_m[k] = s.non_finite ? std::nan("") : p(k);
  s.m.sequence = ++sequence_;  // OpenIGTLink has no frame counter: the order of arrival on one TCP stream
  s.m.arrival_ns = arrival_ns - options_.loop_epoch_ns;
  if (d.pose.timestamp == 0) {
    // Timestamp 0 means "none" in OpenIGTLink: the arrival is the best instant known.
    counters_.untimed.fetch_add(1);
    s.m.timestamp_ns = s.m.arrival_ns;
  } else {
    s.m.timestamp_ns = mapper_.map(d.pose.timestamp_ns, arrival_ns);
    const clock_sync::ClockEvent ev = mapper_.last_event();
    if (options_.clock == clock_sync::ClockMode::kEstimated &&
        (ev == clock_sync::ClockEvent::kStepAhead || ev == clock_sync::ClockEvent::kStepBack))
      counters_.clock_steps.fetch_add(1);
  }
  if (!ring_->try_push(s)) {
    counters_.ring_full.fetch_add(1);
    return;
  }
  if (!s.non_finite) counters_.accepted.fetch_add(1);
}

std::optional<control::PositionMeasurement> IgtlPositionSource::poll() {
  std::optional<control::PositionMeasurement> newest;
  bool newest_non_finite = false;
  Slot s;
  while (ring_->try_pop(s)) {
    if (s.non_finite) ++stats_.rejected_non_finite;
    // A non-finite measurement is sticky for this poll, as in the datagram source.
    if (newest_non_finite && !s.non_finite) continue;
    newest = s.m;
    newest_non_finite = s.non_finite;
  }
  if (newest && !newest_non_finite) ++stats_.received;
  stats_.rejected_malformed = counters_.wrong_version.load(std::memory_order_relaxed) +
                              counters_.wrong_type.load(std::memory_order_relaxed) +
                              counters_.wrong_device.load(std::memory_order_relaxed) +
                              counters_.wrong_body_size.load(std::memory_order_relaxed) +
                              counters_.wrong_crc.load(std::memory_order_relaxed) +
                              counters_.no_element.load(std::memory_order_relaxed) +
                              counters_.non_rigid.load(std::memory_order_relaxed) +
                              counters_.flood.load(std::memory_order_relaxed);
  return newest;
}

}  // namespace ema::drivers::igtl
