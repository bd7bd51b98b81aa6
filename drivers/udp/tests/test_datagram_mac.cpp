// Version 2 of the position datagram: the layout, the tag, and the rejections that only a key makes.
#include "drivers/udp/position_datagram.hpp"
#include "drivers/udp/tests/test_key.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

using namespace ema::drivers::udp;
using ema::drivers::udp::testing::counting_key;

PositionDatagram sample() {
  PositionDatagram d;
  d.axes = 1;
  d.sequence = 42;
  d.timestamp_ns = 1'000'000'123;
  d.position_m[0] = 2.5e-3;
  d.quality = 0.5F;
  return d;
}

std::array<std::uint8_t, kDatagramMacLen> signed_bytes(const PositionDatagram& d, const DatagramKey& k) {
  std::array<std::uint8_t, kDatagramMacLen> b{};
  encode(d, k, b);
  return b;
}

TEST(drivers_udp_DatagramMac, VersionTwoIsVersionOnesLayoutWithItsVersionByteAndATag) {
  const auto key = counting_key();
  const auto v2 = signed_bytes(sample(), *key);
  std::array<std::uint8_t, kDatagramLen> v1{};
  encode(sample(), v1);
  // Bytes 0..51 differ only in the version byte (4); the CRC (52..55) covers the version, so it differs too.
  EXPECT_EQ(kDatagramMacLen, 88U);
  EXPECT_EQ(v2[4], 2);
  for (std::size_t i = 0; i < 52; ++i)
    if (i != 4) {
      EXPECT_EQ(v2[i], v1[i]) << "byte " << i;
    }
  std::uint32_t crc = 0;
  std::memcpy(&crc, v2.data() + 52, 4);
  EXPECT_EQ(crc, crc32_ieee(std::span<const std::uint8_t>(v2.data(), 52)));
}

TEST(drivers_udp_DatagramMac, SignedDatagramDecodesWithItsKeyOnly) {
  const auto key = counting_key();
  const auto b = signed_bytes(sample(), *key);
  const DecodedDatagram d = decode(b, key.get());
  ASSERT_TRUE(d.ok()) << to_string(d.error);
  EXPECT_EQ(d.datagram.sequence, 42U);
  EXPECT_EQ(decode(b, counting_key(1).get()).error, DatagramError::kBadMac);  // another key: forged
  EXPECT_EQ(decode(b).error, DatagramError::kWrongVersion);  // no key: a version that cannot be checked
}

TEST(drivers_udp_DatagramMac, VersionOneIsUnauthenticatedWhileKeyed) {
  std::array<std::uint8_t, kDatagramLen> v1{};
  encode(sample(), v1);
  EXPECT_EQ(decode(v1, counting_key().get()).error, DatagramError::kUnauthenticated);
}

TEST(drivers_udp_DatagramMac, EveryBitFlipIsCaughtAndAFlipBehindARecomputedCrcIsABadMac) {
  const auto key = counting_key();
  const auto good = signed_bytes(sample(), *key);
  for (std::size_t bit = 0; bit < kDatagramMacLen * 8; ++bit) {
    auto b = good;
    b[bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    EXPECT_FALSE(decode(b, key.get()).ok()) << "bit " << bit;
  }
  // A forger who edits a field and recomputes the CRC (anyone can) still fails the tag.
  auto b = good;
  b[20] ^= 0x40;  // the position
  const std::uint32_t crc = crc32_ieee(std::span<const std::uint8_t>(b.data(), 52));
  std::memcpy(b.data() + 52, &crc, 4);
  EXPECT_EQ(decode(b, key.get()).error, DatagramError::kBadMac);
}

TEST(drivers_udp_DatagramMac, LengthMustBeTheVersionsOwn) {
  const auto key = counting_key();
  auto v2 = signed_bytes(sample(), *key);
  EXPECT_EQ(decode(std::span<const std::uint8_t>(v2.data(), kDatagramLen), key.get()).error,
            DatagramError::kWrongLength);  // a version-2 header on 56 bytes: the tag is missing
  std::array<std::uint8_t, kDatagramMacLen> v1_long{};
  encode(sample(), std::span<std::uint8_t, kDatagramLen>(v1_long.data(), kDatagramLen));
  EXPECT_EQ(decode(v1_long).error, DatagramError::kWrongLength);  // version 1 with 32 bytes more
}

// The committed fuzzer seeds were written by drivers/fuzz/make_position_corpus.py with Python's own
// hmac and zlib, not with this code: each decodes with the test key and re-encodes to the same bytes,
// so the tag here is HMAC-SHA-512 truncated to 32 bytes, as docs/position-datagram.md says.
TEST(drivers_udp_DatagramMac, CommittedSeedsFromAnIndependentEncoderDecodeAndReencodeIdentically) {
  const auto key = counting_key();
  int v1_seen = 0, v2_seen = 0;
  for (const char* name : {"v1_1axis", "v1_3axes", "v2_1axis", "v2_3axes", "v2_nan"}) {
    std::ifstream f(std::string(EMA_POSITION_CORPUS_DIR) + "/" + name, std::ios::binary);
    ASSERT_TRUE(f) << name;
    const std::vector<std::uint8_t> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    ASSERT_GE(raw.size(), 1 + kDatagramLen) << name;
    const std::span<const std::uint8_t> dg(raw.data() + 1, raw.size() - 1);  // after the harness's mode byte
    const bool v2 = dg.size() == kDatagramMacLen;
    const DecodedDatagram d = decode(dg, v2 ? key.get() : nullptr);
    ASSERT_TRUE(d.ok() || d.error == DatagramError::kNonFinite) << name << ": " << to_string(d.error);
    std::vector<std::uint8_t> again(dg.size());
    if (v2) encode(d.datagram, *key, std::span<std::uint8_t, kDatagramMacLen>(again.data(), kDatagramMacLen));
    else encode(d.datagram, std::span<std::uint8_t, kDatagramLen>(again.data(), kDatagramLen));
    EXPECT_TRUE(std::equal(again.begin(), again.end(), dg.begin())) << name;
    ++(v2 ? v2_seen : v1_seen);
  }
  EXPECT_EQ(v1_seen, 2);
  EXPECT_EQ(v2_seen, 3);
}

}  // namespace
