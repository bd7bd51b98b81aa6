// The position datagram from the imaging/tracking computer to the controller (docs/position-datagram.md):
// fixed layout, little-endian, magic + version, sequence number, image timestamp, position per axis,
// quality and a CRC-32; version 2 appends an HMAC-SHA-512-256 tag over those 56 bytes (datagram_key.hpp).
// The encoder and decoder allocate nothing and may be called from the real-time thread.
#pragma once

#include "drivers/udp/datagram_key.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace ema::drivers::udp {

inline constexpr std::uint32_t kDatagramMagic = 0x50414D45U;  ///< "EMAP" in the first four bytes
inline constexpr std::uint8_t kDatagramVersion = 1;        ///< unauthenticated (no key configured)
inline constexpr std::uint8_t kDatagramVersionMac = 2;     ///< version 1's layout plus a tag
inline constexpr std::size_t kDatagramLen = 56;            ///< [bytes] every version-1 datagram
inline constexpr std::size_t kDatagramMacLen = kDatagramLen + kTagLen;  ///< [bytes] every version-2 datagram
inline constexpr int kDatagramMaxAxes = 3;

/// One tracker frame as it travels.
struct PositionDatagram {
  std::uint8_t axes = 1;                     ///< 1..3 axes carried (the rest of position_m is zero)
  std::uint16_t flags = 0;                   ///< reserved, 0 in version 1
  std::uint32_t sequence = 0;                ///< tracker frame counter, +1 per frame, wraps
  std::int64_t timestamp_ns = 0;             ///< [ns] image time on the tracker's clock
  std::array<double, kDatagramMaxAxes> position_m{};  ///< [m] microrobot position per axis
  float quality = 1.0F;                      ///< [1] 0..1 tracker confidence
};

/// Why a datagram was rejected.
enum class DatagramError : std::uint8_t {
  kNone,
  kWrongLength,   ///< neither kDatagramLen nor kDatagramMacLen, or not the length of its version
  kWrongMagic,    ///< not a position datagram
  kWrongVersion,  ///< not 1 or 2, or version 2 while no key is configured (it cannot be checked)
  kWrongCrc,      ///< corrupted on the way
  kUnauthenticated,  ///< version 1 while a key is configured
  kBadMac,        ///< version 2 whose tag is not the configured key's: forged, or another key
  kBadValue,      ///< axes outside 1..3, flags set, quality outside 0..1
  kNonFinite,     ///< NaN or infinite position or quality
};

const char* to_string(DatagramError e);

/// The fields are decoded when error is kNone or kNonFinite (a well-formed datagram carrying NaN or
/// infinity, which the receiver still hands to the loop); after any other error they are unspecified.
struct DecodedDatagram {
  DatagramError error = DatagramError::kNone;
  PositionDatagram datagram{};
  bool ok() const { return error == DatagramError::kNone; }
};

/// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial 0xFFFFFFFF, final XOR 0xFFFFFFFF; check
/// value of "123456789" is 0xCBF43926).
std::uint32_t crc32_ieee(std::span<const std::uint8_t> bytes);

/// Writes d into out (kDatagramLen bytes) as version 1 with the CRC filled in. Axes above d.axes are
/// sent as zero.
void encode(const PositionDatagram& d, std::span<std::uint8_t, kDatagramLen> out);

/// Writes d into out (kDatagramMacLen bytes) as version 2: version 1's layout with version 2 and its
/// CRC, then key's tag over those 56 bytes.
void encode(const PositionDatagram& d, const DatagramKey& key, std::span<std::uint8_t, kDatagramMacLen> out);

/// Decodes bytes; checks, in order: length, magic, version, CRC, authentication, field values,
/// finiteness. Without a key only version 1 is accepted; with one only version 2 whose tag is key's.
DecodedDatagram decode(std::span<const std::uint8_t> bytes, const DatagramKey* key = nullptr);

}  // namespace ema::drivers::udp
