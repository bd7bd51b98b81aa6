// libFuzzer target for the position datagram decoder (drivers/udp/), versions 1 and 2. The first input
// byte is the harness's mode, the rest the datagram: bit 0 rewrites the CRC (bytes 52..55) and bit 1 the
// tag (bytes 56..87 of an 88-byte input) for the mutated bytes, with the fixed test key (0x00, 0x01, ...,
// 0x1f), so that mutations get past the integrity checks to the field checks behind them; bit 2 decodes
// with that key (version 2 only), without it version 1 only. Seeds: corpus/position_datagram/, written by
// make_position_corpus.py. Besides "no crash, no UB": a datagram the decoder accepts re-encodes and
// decodes to the same fields.
#include "drivers/udp/position_datagram.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

using namespace ema::drivers::udp;

const DatagramKey& test_key() {
  static const std::unique_ptr<DatagramKey> key = [] {
    std::array<std::uint8_t, kKeyLen> b{};
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(i);
    auto r = DatagramKey::from_bytes(b);
    if (!r.key) std::abort();
    return std::move(r.key);
  }();
  return *key;
}

void check_round_trip(const DecodedDatagram& d, const DatagramKey* key) {
  std::array<std::uint8_t, kDatagramMacLen> again{};
  if (key) encode(d.datagram, *key, again);
  else encode(d.datagram, std::span<std::uint8_t, kDatagramLen>(again.data(), kDatagramLen));
  // Unused axes may hold any finite value in an accepted datagram (the encoder zeroes them), so compare
  // the decoded fields rather than the raw bytes.
  const DecodedDatagram e =
      decode(std::span<const std::uint8_t>(again.data(), key ? kDatagramMacLen : kDatagramLen), key);
  if (!e.ok() || e.datagram.sequence != d.datagram.sequence ||
      e.datagram.timestamp_ns != d.datagram.timestamp_ns || e.datagram.axes != d.datagram.axes ||
      std::memcmp(&e.datagram.quality, &d.datagram.quality, sizeof(float)) != 0)
    std::abort();
  for (int k = 0; k < d.datagram.axes; ++k)
    if (std::memcmp(&e.datagram.position_m[static_cast<std::size_t>(k)],
                    &d.datagram.position_m[static_cast<std::size_t>(k)], sizeof(double)) != 0)
      std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  std::vector<std::uint8_t> dg(data + 1, data + size);
  if ((mode & 1U) && dg.size() >= kDatagramLen) {
    const std::uint32_t crc = crc32_ieee(std::span<const std::uint8_t>(dg.data(), 52));
    std::memcpy(dg.data() + 52, &crc, sizeof crc);
  }
  if ((mode & 2U) && dg.size() == kDatagramMacLen)
    test_key().tag(std::span<const std::uint8_t>(dg.data(), kDatagramLen),
                   std::span<std::uint8_t, kTagLen>(dg.data() + kDatagramLen, kTagLen));
  const DatagramKey* key = (mode & 4U) ? &test_key() : nullptr;
  const DecodedDatagram d = decode(dg, key);
  if (d.ok()) check_round_trip(d, key);
  return 0;
}
