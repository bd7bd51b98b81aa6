// The position datagram codec: layout, CRC and every rejection reason.
#include "drivers/udp/position_datagram.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace {

using namespace ema::drivers::udp;

PositionDatagram sample() {
  PositionDatagram d;
  d.axes = 2;
  d.sequence = 0x01020304U;
  d.timestamp_ns = 123'456'789'012LL;
  d.position_m = {1.5e-3, -2.25e-3, 0.0};
  d.quality = 0.75F;
  return d;
}

std::array<std::uint8_t, kDatagramLen> bytes_of(const PositionDatagram& d) {
  std::array<std::uint8_t, kDatagramLen> b{};
  encode(d, b);
  return b;
}

// Re-computes the CRC after a field was edited on purpose (so that the field check, not the CRC, fires).
void reseal(std::array<std::uint8_t, kDatagramLen>& b) {
  const std::uint32_t crc = crc32_ieee(std::span<const std::uint8_t>(b.data(), 52));
  std::memcpy(b.data() + 52, &crc, 4);
}

TEST(drivers_udp_Datagram, Crc32MatchesTheIeeeCheckValue) {
  // The catalogued check value of CRC-32/ISO-HDLC (IEEE 802.3) over "123456789".
  const char* s = "123456789";
  EXPECT_EQ(crc32_ieee(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s), 9)), 0xCBF43926U);
}

TEST(drivers_udp_Datagram, LayoutPutsMagicVersionAndSequenceWhereTheDocumentSays) {
  const auto b = bytes_of(sample());
  // "EMAP" little-endian 0x50414D45, version 1 at byte 4, axes at 5, sequence LE at 8..11.
  EXPECT_EQ(b[0], 'E');
  EXPECT_EQ(b[1], 'M');
  EXPECT_EQ(b[2], 'A');
  EXPECT_EQ(b[3], 'P');
  EXPECT_EQ(b[4], 1);
  EXPECT_EQ(b[5], 2);
  EXPECT_EQ(b[8], 0x04);
  EXPECT_EQ(b[11], 0x01);
}

TEST(drivers_udp_Datagram, RoundTripKeepsEveryField) {
  const DecodedDatagram d = decode(bytes_of(sample()));
  ASSERT_TRUE(d.ok()) << to_string(d.error);
  EXPECT_EQ(d.datagram.axes, 2);
  EXPECT_EQ(d.datagram.sequence, 0x01020304U);
  EXPECT_EQ(d.datagram.timestamp_ns, 123'456'789'012LL);
  EXPECT_EQ(d.datagram.position_m[0], 1.5e-3);
  EXPECT_EQ(d.datagram.position_m[1], -2.25e-3);
  EXPECT_EQ(d.datagram.quality, 0.75F);
}

TEST(drivers_udp_Datagram, ShortAndLongDatagramsAreWrongLength) {
  const auto b = bytes_of(sample());
  EXPECT_EQ(decode(std::span<const std::uint8_t>(b.data(), kDatagramLen - 1)).error, DatagramError::kWrongLength);
  std::vector<std::uint8_t> longer(b.begin(), b.end());
  longer.push_back(0);
  EXPECT_EQ(decode(longer).error, DatagramError::kWrongLength);
  EXPECT_EQ(decode(std::span<const std::uint8_t>()).error, DatagramError::kWrongLength);
}

TEST(drivers_udp_Datagram, WrongMagicAndVersionAreRejectedBeforeTheCrc) {
  auto b = bytes_of(sample());
  b[0] = 'X';
  EXPECT_EQ(decode(b).error, DatagramError::kWrongMagic);
  b = bytes_of(sample());
  b[4] = 3;  // a future version (2 is the authenticated one): not understood, whatever its CRC
  EXPECT_EQ(decode(b).error, DatagramError::kWrongVersion);
}

TEST(drivers_udp_Datagram, EverySingleBitFlipOfThePayloadIsCaught) {
  // CRC-32 detects every single-bit error; flips in magic/version are caught earlier by their checks.
  const auto good = bytes_of(sample());
  for (std::size_t bit = 0; bit < kDatagramLen * 8; ++bit) {
    auto b = good;
    b[bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    EXPECT_FALSE(decode(b).ok()) << "bit " << bit;
  }
}

TEST(drivers_udp_Datagram, NonFinitePositionOrQualityIsReportedAsNonFinite) {
  PositionDatagram d = sample();
  d.position_m[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decode(bytes_of(d)).error, DatagramError::kNonFinite);
  d = sample();
  d.position_m[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(decode(bytes_of(d)).error, DatagramError::kNonFinite);
  d = sample();
  d.quality = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(decode(bytes_of(d)).error, DatagramError::kNonFinite);
}

TEST(drivers_udp_Datagram, NonFiniteDatagramStillCarriesItsFields) {
  // The receiver hands a non-finite datagram to the loop (docs/position-datagram.md), so its sequence,
  // timestamp and axes must be decoded like those of an accepted one.
  PositionDatagram d = sample();
  d.position_m[0] = std::numeric_limits<double>::quiet_NaN();
  const DecodedDatagram r = decode(bytes_of(d));
  ASSERT_EQ(r.error, DatagramError::kNonFinite);
  EXPECT_EQ(r.datagram.sequence, d.sequence);
  EXPECT_EQ(r.datagram.timestamp_ns, d.timestamp_ns);
  EXPECT_EQ(r.datagram.axes, d.axes);
  EXPECT_TRUE(std::isnan(r.datagram.position_m[0]));
}

TEST(drivers_udp_Datagram, OutOfRangeFieldsAreBadValues) {
  PositionDatagram d = sample();
  d.quality = 1.5F;
  EXPECT_EQ(decode(bytes_of(d)).error, DatagramError::kBadValue);
  auto b = bytes_of(sample());
  b[5] = 4;  // four axes
  reseal(b);
  EXPECT_EQ(decode(b).error, DatagramError::kBadValue);
  b = bytes_of(sample());
  b[48] = 1;  // reserved must be zero
  reseal(b);
  EXPECT_EQ(decode(b).error, DatagramError::kBadValue);
}

}  // namespace
