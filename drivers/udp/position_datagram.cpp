#include "drivers/udp/position_datagram.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace ema::drivers::udp {
namespace {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");

constexpr std::size_t kOffMagic = 0;
constexpr std::size_t kOffVersion = 4;
constexpr std::size_t kOffAxes = 5;
constexpr std::size_t kOffFlags = 6;
constexpr std::size_t kOffSequence = 8;
constexpr std::size_t kOffTimestamp = 12;
constexpr std::size_t kOffPosition = 20;
constexpr std::size_t kOffQuality = 44;
constexpr std::size_t kOffReserved = 48;
constexpr std::size_t kOffCrc = 52;
static_assert(kOffCrc + 4 == kDatagramLen);

template <class T>
void put(std::span<std::uint8_t> out, std::size_t off, T v) {
  std::memcpy(out.data() + off, &v, sizeof v);
}

template <class T>
T get(std::span<const std::uint8_t> in, std::size_t off) {
  T v;
  std::memcpy(&v, in.data() + off, sizeof v);
  return v;
}

}  // namespace

const char* to_string(DatagramError e) {
  switch (e) {
    case DatagramError::kNone: return "ok";
    case DatagramError::kWrongLength: return "wrong length";
    case DatagramError::kWrongMagic: return "wrong magic";
    case DatagramError::kWrongVersion: return "wrong version";
    case DatagramError::kWrongCrc: return "wrong CRC";
    case DatagramError::kUnauthenticated: return "unauthenticated";
    case DatagramError::kBadMac: return "bad MAC";
    case DatagramError::kBadValue: return "bad value";
    case DatagramError::kNonFinite: return "non-finite value";
  }
  return "?";
}

std::uint32_t crc32_ieee(std::span<const std::uint8_t> bytes) {
  std::uint32_t crc = 0xFFFFFFFFU;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc & 1U) ? (crc >> 1) ^ 0xEDB88320U : crc >> 1;
  }
  return crc ^ 0xFFFFFFFFU;
}

namespace {

// Version 1's 56 bytes with the given version and the CRC over them.
void encode_layout(const PositionDatagram& d, std::uint8_t version, std::span<std::uint8_t> out) {
  std::memset(out.data(), 0, kDatagramLen);
  put(out, kOffMagic, kDatagramMagic);
  put(out, kOffVersion, version);
  put(out, kOffAxes, d.axes);
  put(out, kOffFlags, d.flags);
  put(out, kOffSequence, d.sequence);
  put(out, kOffTimestamp, d.timestamp_ns);
  for (int k = 0; k < kDatagramMaxAxes; ++k) {
    const double p = k < d.axes ? d.position_m[static_cast<std::size_t>(k)] : 0.0;
    put(out, kOffPosition + 8 * static_cast<std::size_t>(k), p);
  }
  put(out, kOffQuality, d.quality);
  put(out, kOffReserved, std::uint32_t{0});
  put(out, kOffCrc, crc32_ieee(std::span<const std::uint8_t>(out.data(), kOffCrc)));
}

}  // namespace

void encode(const PositionDatagram& d, std::span<std::uint8_t, kDatagramLen> out) {
  encode_layout(d, kDatagramVersion, out);
}

void encode(const PositionDatagram& d, const DatagramKey& key, std::span<std::uint8_t, kDatagramMacLen> out) {
  encode_layout(d, kDatagramVersionMac, out);
  key.tag(out.first<kDatagramLen>(), out.last<kTagLen>());
}

DecodedDatagram decode(std::span<const std::uint8_t> in, const DatagramKey* key) {
  DecodedDatagram r;
  if (in.size() != kDatagramLen && in.size() != kDatagramMacLen) return {DatagramError::kWrongLength, {}};
  if (get<std::uint32_t>(in, kOffMagic) != kDatagramMagic) return {DatagramError::kWrongMagic, {}};
  const auto version = get<std::uint8_t>(in, kOffVersion);
  if (version != kDatagramVersion && version != kDatagramVersionMac) return {DatagramError::kWrongVersion, {}};
  if (in.size() != (version == kDatagramVersion ? kDatagramLen : kDatagramMacLen))
    return {DatagramError::kWrongLength, {}};
  if (get<std::uint32_t>(in, kOffCrc) != crc32_ieee(in.first(kOffCrc))) return {DatagramError::kWrongCrc, {}};
  // Without a key a tag cannot be checked, so version 2 is as unknown as version 9; with one, version 1
  // is anybody's.
  if (version == kDatagramVersionMac && key == nullptr) return {DatagramError::kWrongVersion, {}};
  if (version == kDatagramVersion && key != nullptr) return {DatagramError::kUnauthenticated, {}};
  if (key != nullptr && !key->verify(in.first<kDatagramLen>(), in.subspan<kDatagramLen, kTagLen>()))
    return {DatagramError::kBadMac, {}};
  PositionDatagram& d = r.datagram;
  d.axes = get<std::uint8_t>(in, kOffAxes);
  d.flags = get<std::uint16_t>(in, kOffFlags);
  d.sequence = get<std::uint32_t>(in, kOffSequence);
  d.timestamp_ns = get<std::int64_t>(in, kOffTimestamp);
  for (int k = 0; k < kDatagramMaxAxes; ++k)
    d.position_m[static_cast<std::size_t>(k)] = get<double>(in, kOffPosition + 8 * static_cast<std::size_t>(k));
  d.quality = get<float>(in, kOffQuality);
  if (d.axes < 1 || d.axes > kDatagramMaxAxes || d.flags != 0 || get<std::uint32_t>(in, kOffReserved) != 0) {
    r.error = DatagramError::kBadValue;
    return r;
  }
  for (const double p : d.position_m) {
    if (!std::isfinite(p)) {
      r.error = DatagramError::kNonFinite;
      return r;
    }
  }
  if (!std::isfinite(d.quality)) r.error = DatagramError::kNonFinite;
  else if (d.quality < 0.0F || d.quality > 1.0F) r.error = DatagramError::kBadValue;
  return r;
}

}  // namespace ema::drivers::udp
