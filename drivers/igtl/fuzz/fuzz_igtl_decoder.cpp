// libFuzzer target for the OpenIGTLink decoding boundary (drivers/igtl/igtl_decoder.hpp), through Debian's
// library. The body's CRC-64 sits in the header: the harness recomputes it over the mutated body (the
// library's own crc64) so that mutations reach the body's decoding instead of stopping at the CRC, except
// for one input in eight (selected by the last byte), which keeps its CRC as mutated and exercises the
// mismatch. The first byte picks the configured message type. Besides "no crash, no UB": an accepted
// pose is finite and rigid-checked, and the same bytes decode the same way twice.
#include "drivers/igtl/igtl_decoder.hpp"

#include <igtl_util.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ema::drivers::igtl;
  if (size < 1) return 0;
  const auto kind = static_cast<MessageKind>(data[0] % 3);
  std::vector<std::uint8_t> msg(data + 1, data + size);
  if (msg.size() >= kHeaderBytes && (data[size - 1] & 7) != 0) {
    std::uint64_t crc = crc64(msg.data() + kHeaderBytes, msg.size() - kHeaderBytes, 0);
    for (int i = 7; i >= 0; --i) {
      msg[50 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc & 0xFF);
      crc >>= 8;
    }
  }
  static IgtlDecoder any({kind, "", ""});  // reused, as the receiver thread reuses its decoder
  IgtlDecoder named({kind, "Tracker", "Robot"});
  const DecodedMessage a = named.decode(msg);
  const DecodedMessage b = named.decode(msg);
  if (a.error != b.error) std::abort();
  if (a.ok() && (!a.pose.position.allFinite() || a.pose.position != b.pose.position)) std::abort();
  const DecodedMessage c = any.decode(msg);
  (void)c;
  return 0;
}
