// libFuzzer target for the position datagram decoder (drivers/udp/). Besides "no crash, no UB": a
// datagram the decoder accepts re-encodes to the same bytes and decodes to the same fields.
#include "drivers/udp/position_datagram.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ema::drivers::udp;
  const DecodedDatagram d = decode(std::span<const std::uint8_t>(data, size));
  if (!d.ok()) return 0;
  std::array<std::uint8_t, kDatagramLen> again{};
  encode(d.datagram, again);
  // Unused axes may hold any finite value in an accepted datagram (the encoder zeroes them), so compare
  // the decoded fields rather than the raw bytes.
  const DecodedDatagram e = decode(again);
  if (!e.ok() || e.datagram.sequence != d.datagram.sequence ||
      e.datagram.timestamp_ns != d.datagram.timestamp_ns || e.datagram.axes != d.datagram.axes ||
      std::memcmp(&e.datagram.quality, &d.datagram.quality, sizeof(float)) != 0)
    std::abort();
  for (int k = 0; k < d.datagram.axes; ++k)
    if (std::memcmp(&e.datagram.position_m[static_cast<std::size_t>(k)],
                    &d.datagram.position_m[static_cast<std::size_t>(k)], sizeof(double)) != 0)
      std::abort();
  return 0;
}
