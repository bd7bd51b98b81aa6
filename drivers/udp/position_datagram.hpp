// The position datagram from the imaging/tracking computer to the controller (docs/position-datagram.md):
// fixed layout, little-endian, magic + version, sequence number, image timestamp, position per axis,
// quality and a CRC-32. The encoder and decoder are pure, allocate nothing and may be called from the
// real-time thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace ema::drivers::udp {

inline constexpr std::uint32_t kDatagramMagic = 0x50414D45U;  ///< "EMAP" in the first four bytes
inline constexpr std::uint8_t kDatagramVersion = 1;
inline constexpr std::size_t kDatagramLen = 56;               ///< [bytes] every version-1 datagram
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
  kWrongLength,   ///< shorter or longer than kDatagramLen
  kWrongMagic,    ///< not a position datagram
  kWrongVersion,  ///< a version this decoder does not know
  kWrongCrc,      ///< corrupted on the way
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

/// Writes d into out (kDatagramLen bytes) with the CRC filled in. Axes above d.axes are sent as zero.
void encode(const PositionDatagram& d, std::span<std::uint8_t, kDatagramLen> out);

/// Decodes bytes; checks, in order: length, magic, version, CRC, field values, finiteness.
DecodedDatagram decode(std::span<const std::uint8_t> bytes);

}  // namespace ema::drivers::udp
