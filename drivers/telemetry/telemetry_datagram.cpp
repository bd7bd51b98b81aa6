#include "drivers/telemetry/telemetry_datagram.hpp"

#include "drivers/udp/position_datagram.hpp"

#include <bit>
#include <cstring>

namespace ema::drivers::telemetry {
namespace {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");

/// Sequential little-endian writer over a fixed buffer; the layout below is docs/telemetry.md's.
class Writer {
 public:
  explicit Writer(std::uint8_t* p) : p_(p) {}
  template <class T>
  void put(T v) {
    std::memcpy(p_ + n_, &v, sizeof v);
    n_ += sizeof v;
  }
  template <std::size_t N>
  void put_n(const std::array<double, N>& a, int count) {
    for (int k = 0; k < count; ++k) put(a[static_cast<std::size_t>(k)]);
  }
  std::size_t size() const { return n_; }

 private:
  std::uint8_t* p_;
  std::size_t n_ = 0;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* p) : p_(p) {}
  template <class T>
  T get() {
    T v;
    std::memcpy(&v, p_ + n_, sizeof v);
    n_ += sizeof v;
    return v;
  }
  template <std::size_t N>
  void get_n(std::array<double, N>& a, int count) {
    for (int k = 0; k < count; ++k) a[static_cast<std::size_t>(k)] = get<double>();
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_ = 0;
};

void put_header(Writer& w, const Header& h, std::size_t payload_len) {
  w.put(kMagic);
  w.put(kVersion);
  w.put(static_cast<std::uint8_t>(h.kind));
  w.put(static_cast<std::uint16_t>(payload_len));
  w.put(h.session);
  w.put(h.sequence);
  w.put(h.t_ns);
}

std::size_t finish(std::span<std::uint8_t, kMaxDatagramLen> out, std::size_t len) {
  const std::uint32_t crc = udp::crc32_ieee(std::span<const std::uint8_t>(out.data(), len));
  std::memcpy(out.data() + len, &crc, sizeof crc);
  return len + kCrcLen;
}

// The vectors of a sample in wire order (and the per-axis count each carries).
template <class S, class F>
void for_each_vector(S& s, F&& f) {
  f(s.y_m), f(s.yd_m), f(s.e_m), f(s.u_tpm), f(s.uraw_tpm), f(s.vhat_mps), f(s.vfhat_mps), f(s.workspace_min_m),
      f(s.workspace_max_m);
}
template <class S, class F>
void for_each_scalar(S& s, F&& f) {
  f(s.gradient_cap_tpm), f(s.tracker_rate_hz), f(s.tracker_latency_s), f(s.estimator_age_s),
      f(s.estimator_sigma_m), f(s.estimator_nis), f(s.wake_p50_us), f(s.wake_p99_us), f(s.wake_max_us),
      f(s.compute_p50_us), f(s.compute_p99_us), f(s.compute_max_us);
}
template <class S, class F>
void for_each_counter(S& s, F&& f) {
  f(s.loop_cycles), f(s.loop_overruns), f(s.ring_dropped), f(s.send_failed);
}

bool decode_sample(Reader& r, std::size_t payload_len, TelemetrySample& s, DecodeError& err) {
  if (payload_len < kSampleFixedLen) return err = DecodeError::kWrongPayload, false;
  s.axes = r.get<std::uint8_t>();
  s.coils = r.get<std::uint8_t>();
  if (s.coils < 1 || s.coils > kMaxCoils) return err = DecodeError::kBadValue, false;
  if (payload_len != kSampleFixedLen + kSampleCoilLen * s.coils) return err = DecodeError::kWrongPayload, false;
  s.state = r.get<std::uint8_t>();
  s.limited_by = r.get<std::uint8_t>();
  s.flags = r.get<std::uint8_t>();
  s.arm_blockers = r.get<std::uint8_t>();
  const auto reserved16 = r.get<std::uint16_t>();
  s.fault_flags = r.get<std::uint32_t>();
  const auto reserved32 = r.get<std::uint32_t>();
  if (s.axes < 1 || s.axes > kMaxAxes || s.state > kMaxState || (s.limited_by & ~3U) != 0 ||
      (s.flags & ~kFlagsKnown) != 0 || (s.arm_blockers & ~0x0FU) != 0 || reserved16 != 0 || reserved32 != 0)
    return err = DecodeError::kBadValue, false;
  // Every vector occupies three slots on the wire; the ones above s.axes are zero.
  for_each_vector(s, [&r](std::array<double, kMaxAxes>& v) { r.get_n(v, kMaxAxes); });
  for_each_scalar(s, [&r](double& v) { v = r.get<double>(); });
  for_each_counter(s, [&r](std::uint64_t& v) { v = r.get<std::uint64_t>(); });
  for (int j = 0; j < s.coils; ++j) {
    const auto i = static_cast<std::size_t>(j);
    s.current_a[i] = r.get<double>();
    s.current_limit_a[i] = r.get<double>();
    s.temperature_c[i] = r.get<double>();
  }
  return true;
}

bool decode_event(Reader& r, std::size_t payload_len, TelemetryEvent& e, DecodeError& err) {
  if (payload_len != kEventLen) return err = DecodeError::kWrongPayload, false;
  const auto type = r.get<std::uint8_t>();
  e.from_state = r.get<std::uint8_t>();
  e.to_state = r.get<std::uint8_t>();
  const auto reserved8 = r.get<std::uint8_t>();
  e.fault_flags = r.get<std::uint32_t>();
  e.new_faults = r.get<std::uint32_t>();
  const auto reserved32 = r.get<std::uint32_t>();
  if (type < 1 || type > 3 || (e.from_state > kMaxState && e.from_state != 255) || e.to_state > kMaxState ||
      reserved8 != 0 || reserved32 != 0 || (e.new_faults & ~e.fault_flags) != 0)
    return err = DecodeError::kBadValue, false;
  e.type = static_cast<EventType>(type);
  return true;
}

}  // namespace

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return "ok";
    case DecodeError::kWrongLength: return "wrong length";
    case DecodeError::kWrongMagic: return "wrong magic";
    case DecodeError::kWrongVersion: return "wrong version";
    case DecodeError::kWrongCrc: return "wrong CRC";
    case DecodeError::kWrongKind: return "wrong kind";
    case DecodeError::kWrongPayload: return "wrong payload length";
    case DecodeError::kBadValue: return "bad value";
  }
  return "?";
}

std::size_t encode_sample(const Header& hdr, const TelemetrySample& s, std::span<std::uint8_t, kMaxDatagramLen> out) {
  Header h = hdr;
  h.kind = Kind::kSample;
  const std::size_t payload = kSampleFixedLen + kSampleCoilLen * s.coils;
  Writer w(out.data());
  put_header(w, h, payload);
  w.put(s.axes), w.put(s.coils), w.put(s.state), w.put(s.limited_by), w.put(s.flags), w.put(s.arm_blockers);
  w.put(std::uint16_t{0});
  w.put(s.fault_flags);
  w.put(std::uint32_t{0});
  for_each_vector(s, [&w, &s](const std::array<double, kMaxAxes>& v) {
    for (int k = 0; k < kMaxAxes; ++k) w.put(k < s.axes ? v[static_cast<std::size_t>(k)] : 0.0);
  });
  for_each_scalar(s, [&w](double v) { w.put(v); });
  for_each_counter(s, [&w](std::uint64_t v) { w.put(v); });
  for (int j = 0; j < s.coils; ++j) {
    const auto i = static_cast<std::size_t>(j);
    w.put(s.current_a[i]), w.put(s.current_limit_a[i]), w.put(s.temperature_c[i]);
  }
  return finish(out, w.size());
}

std::size_t encode_event(const Header& hdr, const TelemetryEvent& e, std::span<std::uint8_t, kMaxDatagramLen> out) {
  Header h = hdr;
  h.kind = Kind::kEvent;
  Writer w(out.data());
  put_header(w, h, kEventLen);
  w.put(static_cast<std::uint8_t>(e.type)), w.put(e.from_state), w.put(e.to_state), w.put(std::uint8_t{0});
  w.put(e.fault_flags), w.put(e.new_faults), w.put(std::uint32_t{0});
  return finish(out, w.size());
}

Decoded decode(std::span<const std::uint8_t> bytes) {
  Decoded d;
  if (bytes.size() < kHeaderLen + kCrcLen || bytes.size() > kMaxDatagramLen) return d.error = DecodeError::kWrongLength, d;
  Reader r(bytes.data());
  if (r.get<std::uint32_t>() != kMagic) return d.error = DecodeError::kWrongMagic, d;
  if (r.get<std::uint8_t>() != kVersion) return d.error = DecodeError::kWrongVersion, d;
  const auto kind = r.get<std::uint8_t>();
  const auto payload_len = r.get<std::uint16_t>();
  if (bytes.size() != kHeaderLen + payload_len + kCrcLen) return d.error = DecodeError::kWrongLength, d;
  std::uint32_t crc = 0;
  std::memcpy(&crc, bytes.data() + bytes.size() - kCrcLen, sizeof crc);
  if (crc != udp::crc32_ieee(bytes.first(bytes.size() - kCrcLen))) return d.error = DecodeError::kWrongCrc, d;
  d.header.session = r.get<std::uint32_t>();
  d.header.sequence = r.get<std::uint32_t>();
  d.header.t_ns = r.get<std::int64_t>();
  if (kind == static_cast<std::uint8_t>(Kind::kSample)) {
    d.header.kind = Kind::kSample;
    decode_sample(r, payload_len, d.sample, d.error);
  } else if (kind == static_cast<std::uint8_t>(Kind::kEvent)) {
    d.header.kind = Kind::kEvent;
    decode_event(r, payload_len, d.event, d.error);
  } else {
    d.error = DecodeError::kWrongKind;
  }
  return d;
}

void fix_crc(std::span<std::uint8_t> bytes) {
  if (bytes.size() < kHeaderLen + kCrcLen) return;
  const std::uint32_t crc = udp::crc32_ieee(bytes.first(bytes.size() - kCrcLen));
  std::memcpy(bytes.data() + bytes.size() - kCrcLen, &crc, sizeof crc);
}

}  // namespace ema::drivers::telemetry
