#include "drivers/can/protocol.hpp"

#include <cmath>
#include <span>

namespace ema::drivers::can {

namespace {

std::span<std::uint8_t> payload(Frame& f) { return {f.data.data(), f.len}; }
std::span<const std::uint8_t> payload(const Frame& f) { return {f.data.data(), f.len}; }

Frame make_frame(std::uint32_t id, std::uint8_t len, bool fd = false) {
  Frame f;
  f.id = id;
  f.len = len;
  f.fd = fd;
  return f;
}

void put_u16(Frame& f, std::size_t at, std::uint16_t v) {
  f.data[at] = static_cast<std::uint8_t>(v & 0xFFU);
  f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
}

std::uint16_t get_u16(const Frame& f, std::size_t at) {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}

// Two 12-bit two's complement values in three bytes, little-endian bit order: value a in bits 0..11,
// value b in bits 12..23 (DBC start bits 24k and 24k+12, @1-).
void put_pair12(Frame& f, std::size_t at, std::int16_t a, std::int16_t b) {
  const auto ua = static_cast<std::uint16_t>(a) & 0x0FFFU;
  const auto ub = static_cast<std::uint16_t>(b) & 0x0FFFU;
  f.data[at] = static_cast<std::uint8_t>(ua & 0xFFU);
  f.data[at + 1] = static_cast<std::uint8_t>((ua >> 8) | ((ub & 0x0FU) << 4));
  f.data[at + 2] = static_cast<std::uint8_t>(ub >> 4);
}

std::int16_t sign_extend12(unsigned raw) {
  const int v = static_cast<int>(raw & 0x0FFFU);
  return static_cast<std::int16_t>((v & 0x800) != 0 ? v - 0x1000 : v);
}

void get_pair12(const Frame& f, std::size_t at, std::int16_t& a, std::int16_t& b) {
  const unsigned b0 = f.data[at], b1 = f.data[at + 1], b2 = f.data[at + 2];
  a = sign_extend12(b0 | ((b1 & 0x0FU) << 8));
  b = sign_extend12((b1 >> 4) | (b2 << 4));
}

std::int16_t clamp_counts(std::int16_t c) {
  if (c > kSetpointMaxCounts) return kSetpointMaxCounts;
  if (c < kSetpointMinCounts) return kSetpointMinCounts;
  return c;
}

void protect(Frame& f, std::uint8_t counter) {
  e2e_protect(payload(f), e2e_data_id(f.id), static_cast<std::uint8_t>(counter % kE2eCounterModulo));
}

// Common guard of every decoder: identifier, format and length first, then the CRC.
DecodeError check_frame(const Frame& f, std::uint32_t id, std::uint8_t len, bool fd, bool e2e) {
  if (f.id != id) return DecodeError::kWrongId;
  if (f.fd != fd) return DecodeError::kWrongFormat;
  if (f.len != len) return DecodeError::kWrongLength;
  if (e2e && !e2e_crc_ok(payload(f), e2e_data_id(f.id))) return DecodeError::kWrongCrc;
  return DecodeError::kNone;
}

bool node_id_valid(std::uint32_t node) { return node >= kMinNodeId && node <= kMaxNodeId; }

bool state_valid(std::uint8_t s) {
  switch (static_cast<NodeState>(s)) {
    case NodeState::kBootUp:
    case NodeState::kStopped:
    case NodeState::kOperational:
    case NodeState::kPreOperational:
      return true;
  }
  return false;
}

bool nmt_valid(std::uint8_t c) {
  switch (static_cast<NmtCommand>(c)) {
    case NmtCommand::kStart:
    case NmtCommand::kStop:
    case NmtCommand::kEnterPreOperational:
    case NmtCommand::kResetNode:
    case NmtCommand::kResetCommunication:
      return true;
  }
  return false;
}

}  // namespace

// ---- encoders ---------------------------------------------------------------------------------------

Frame encode(const SetpointGroup& m) {
  Frame f = make_frame(setpoint_group_id(m.group), kLenSetpointGroup);
  const auto& c = m.current_counts;
  put_pair12(f, 0, clamp_counts(c[0]), clamp_counts(c[1]));
  put_pair12(f, 3, clamp_counts(c[2]), clamp_counts(c[3]));
  protect(f, m.counter);
  return f;
}

Frame encode(const SetpointFd& m) {
  Frame f = make_frame(kIdSetpointFd, kLenSetpointFd, true);
  for (std::size_t k = 0; k < kMaxCoils; k += 2) {
    put_pair12(f, 3 * (k / 2), clamp_counts(m.current_counts[k]), clamp_counts(m.current_counts[k + 1]));
  }
  protect(f, m.counter);  // bytes 24..29 stay zero (reserved)
  return f;
}

Frame encode(const Sync& m) {
  Frame f = make_frame(kIdSync, kLenSync);
  f.data[0] = static_cast<std::uint8_t>(m.counter % kE2eCounterModulo);
  return f;
}

Frame encode(const Nmt& m) {
  Frame f = make_frame(kIdNmt, kLenNmt);
  f.data[0] = static_cast<std::uint8_t>(m.command);
  f.data[1] = m.node_id;
  return f;
}

Frame encode(const Heartbeat& m) {
  Frame f = make_frame(heartbeat_id(m.node_id), kLenHeartbeat);
  f.data[0] = static_cast<std::uint8_t>(m.state);
  put_u16(f, 1, m.error_flags);
  protect(f, m.counter);
  return f;
}

Frame encode(const Status& m) {
  Frame f = make_frame(status_id(m.node_id), kLenStatus);
  put_u16(f, 0, static_cast<std::uint16_t>(m.current_counts));
  f.data[2] = static_cast<std::uint8_t>(m.temperature_c);
  put_u16(f, 3, m.error_flags);
  f.data[5] = m.supply_counts;
  f.data[6] = static_cast<std::uint8_t>((m.channel & 0x0FU) << 4);
  protect(f, m.counter);
  return f;
}

Frame encode(const Emcy& m) {
  Frame f = make_frame(emcy_id(m.node_id), kLenEmcy);
  put_u16(f, 0, m.error_code);
  f.data[2] = m.error_register;
  f.data[3] = m.channel;
  put_u16(f, 4, m.detail);
  protect(f, m.counter);
  return f;
}

// ---- decoders ---------------------------------------------------------------------------------------

Decoded<SetpointGroup> decode_setpoint_group(const Frame& f) {
  Decoded<SetpointGroup> d;
  const Classified c = classify(f.id);
  if (c.kind != MessageKind::kSetpointGroup) {
    d.error = DecodeError::kWrongId;
    return d;
  }
  d.message.group = c.node_id;
  d.error = check_frame(f, f.id, kLenSetpointGroup, false, true);
  if (!d.ok()) return d;
  auto& cc = d.message.current_counts;
  get_pair12(f, 0, cc[0], cc[1]);
  get_pair12(f, 3, cc[2], cc[3]);
  d.message.counter = e2e_counter(payload(f));
  for (const std::int16_t v : cc) {
    if (v < kSetpointMinCounts) d.error = DecodeError::kBadValue;
  }
  return d;
}

Decoded<SetpointFd> decode_setpoint_fd(const Frame& f) {
  Decoded<SetpointFd> d;
  d.error = check_frame(f, kIdSetpointFd, kLenSetpointFd, true, true);
  if (!d.ok()) return d;
  auto& cc = d.message.current_counts;
  for (std::size_t k = 0; k < kMaxCoils; k += 2) get_pair12(f, 3 * (k / 2), cc[k], cc[k + 1]);
  d.message.counter = e2e_counter(payload(f));
  for (const std::int16_t v : cc) {
    if (v < kSetpointMinCounts) d.error = DecodeError::kBadValue;
  }
  return d;
}

Decoded<Sync> decode_sync(const Frame& f) {
  Decoded<Sync> d;
  d.error = check_frame(f, kIdSync, kLenSync, false, false);
  if (!d.ok()) return d;
  d.message.counter = f.data[0];
  if (d.message.counter >= kE2eCounterModulo) d.error = DecodeError::kBadValue;
  return d;
}

Decoded<Nmt> decode_nmt(const Frame& f) {
  Decoded<Nmt> d;
  d.error = check_frame(f, kIdNmt, kLenNmt, false, false);
  if (!d.ok()) return d;
  if (!nmt_valid(f.data[0]) || f.data[1] > kMaxNodeId) {
    d.error = DecodeError::kBadValue;
    return d;
  }
  d.message.command = static_cast<NmtCommand>(f.data[0]);
  d.message.node_id = f.data[1];
  return d;
}

Decoded<Heartbeat> decode_heartbeat(const Frame& f) {
  Decoded<Heartbeat> d;
  const Classified c = classify(f.id);
  if (c.kind != MessageKind::kHeartbeat) {
    d.error = DecodeError::kWrongId;
    return d;
  }
  d.message.node_id = c.node_id;
  d.error = check_frame(f, f.id, kLenHeartbeat, false, true);
  if (!d.ok()) return d;
  if (!state_valid(f.data[0])) {
    d.error = DecodeError::kBadValue;
    return d;
  }
  d.message.state = static_cast<NodeState>(f.data[0]);
  d.message.error_flags = get_u16(f, 1);
  d.message.counter = e2e_counter(payload(f));
  return d;
}

Decoded<Status> decode_status(const Frame& f) {
  Decoded<Status> d;
  const Classified c = classify(f.id);
  if (c.kind != MessageKind::kStatus) {
    d.error = DecodeError::kWrongId;
    return d;
  }
  d.message.node_id = c.node_id;
  d.error = check_frame(f, f.id, kLenStatus, false, true);
  if (!d.ok()) return d;
  d.message.current_counts = static_cast<std::int16_t>(get_u16(f, 0));
  d.message.temperature_c = static_cast<std::int8_t>(f.data[2]);
  d.message.error_flags = get_u16(f, 3);
  d.message.supply_counts = f.data[5];
  d.message.channel = static_cast<std::uint8_t>(f.data[6] >> 4);
  d.message.counter = e2e_counter(payload(f));
  return d;
}

Decoded<Emcy> decode_emcy(const Frame& f) {
  Decoded<Emcy> d;
  const Classified c = classify(f.id);
  if (c.kind != MessageKind::kEmcy) {
    d.error = DecodeError::kWrongId;
    return d;
  }
  d.message.node_id = c.node_id;
  d.error = check_frame(f, f.id, kLenEmcy, false, true);
  if (!d.ok()) return d;
  d.message.error_code = get_u16(f, 0);
  d.message.error_register = f.data[2];
  d.message.channel = f.data[3];
  d.message.detail = get_u16(f, 4);
  d.message.counter = e2e_counter(payload(f));
  return d;
}

Classified classify(std::uint32_t id) {
  if (id == kIdNmt) return {MessageKind::kNmt, 0};
  if (id == kIdSync) return {MessageKind::kSync, 0};
  if (id == kIdSetpointFd) return {MessageKind::kSetpointFd, 0};
  const auto in_node_range = [id](std::uint32_t base) { return node_id_valid(id - base) && id > base; };
  if (id > kIdEmcyBase && in_node_range(kIdEmcyBase)) {
    return {MessageKind::kEmcy, static_cast<std::uint8_t>(id - kIdEmcyBase)};
  }
  if (id > kIdSetpointBase && id <= kIdSetpointBase + kSetpointGroups) {
    return {MessageKind::kSetpointGroup, static_cast<std::uint8_t>(id - kIdSetpointBase)};
  }
  if (id > kIdStatusBase && in_node_range(kIdStatusBase)) {
    return {MessageKind::kStatus, static_cast<std::uint8_t>(id - kIdStatusBase)};
  }
  if (id > kIdHeartbeatBase && in_node_range(kIdHeartbeatBase)) {
    return {MessageKind::kHeartbeat, static_cast<std::uint8_t>(id - kIdHeartbeatBase)};
  }
  return {};
}

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return "ok";
    case DecodeError::kWrongId: return "wrong identifier";
    case DecodeError::kWrongLength: return "wrong length";
    case DecodeError::kWrongFormat: return "wrong frame format (classic/FD)";
    case DecodeError::kWrongCrc: return "wrong E2E CRC";
    case DecodeError::kBadValue: return "undefined field value";
  }
  return "?";
}

std::int16_t current_to_counts(double current_a, double scale_a_per_count, bool* clamped) {
  const double counts = std::nearbyint(current_a / scale_a_per_count);
  bool clip = false;
  double limited = counts;
  if (counts > kSetpointMaxCounts) {
    limited = kSetpointMaxCounts;
    clip = true;
  } else if (counts < kSetpointMinCounts) {
    limited = kSetpointMinCounts;
    clip = true;
  }
  if (clamped != nullptr) *clamped = clip;
  return static_cast<std::int16_t>(limited);
}

}  // namespace ema::drivers::can
