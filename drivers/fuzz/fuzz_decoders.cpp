// libFuzzer targets for every frame decoder of the coil protocol and for the receive-side supervision.
// One source, one target per decoder: FUZZ_TARGET selects which (see CMakeLists.txt).
//
// Input layout for frame targets: bytes 0..1 identifier (11 bits, little-endian), byte 2 bit 7 = FD,
// bits 0..6 = length (clamped to the format's maximum), the rest = payload. Besides "no crash, no UB",
// every target checks that a frame the decoder accepts decodes the same after re-encoding.
#include "drivers/can/candump.hpp"
#include "drivers/can/driver_supervisor.hpp"
#include "drivers/can/protocol.hpp"
#include "drivers/can/socketcan.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace {

using namespace ema::drivers::can;

[[maybe_unused]] Frame frame_from(const std::uint8_t* data, std::size_t size) {
  Frame f;
  if (size < 3) return f;
  f.id = static_cast<std::uint32_t>(data[0] | (data[1] << 8)) & 0x7FFU;
  f.fd = (data[2] & 0x80U) != 0;
  const std::size_t max = f.fd ? kFdMaxLen : kClassicMaxLen;
  std::size_t len = data[2] & 0x7FU;
  if (len > max) len = max;
  if (len > size - 3) len = size - 3;
  f.len = static_cast<std::uint8_t>(len);
  std::memcpy(f.data.data(), data + 3, len);
  return f;
}

template <class T, class Decode>
[[maybe_unused]] void round_trip(const Frame& f, Decode decode) {
  const Decoded<T> d = decode(f);
  if (!d.ok()) return;
  // Compare through the encoder (structs have padding): the re-decoded message must encode identically.
  const Frame first = encode(d.message);
  const Decoded<T> again = decode(first);
  if (!again.ok()) __builtin_trap();
  const Frame second = encode(again.message);
  if (second.id != first.id || second.len != first.len || second.fd != first.fd || second.data != first.data) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
#if FUZZ_TARGET == 1
  round_trip<SetpointGroup>(frame_from(data, size), decode_setpoint_group);
#elif FUZZ_TARGET == 2
  round_trip<SetpointFd>(frame_from(data, size), decode_setpoint_fd);
#elif FUZZ_TARGET == 3
  round_trip<Sync>(frame_from(data, size), decode_sync);
#elif FUZZ_TARGET == 4
  round_trip<Nmt>(frame_from(data, size), decode_nmt);
#elif FUZZ_TARGET == 5
  round_trip<Heartbeat>(frame_from(data, size), decode_heartbeat);
#elif FUZZ_TARGET == 6
  round_trip<Status>(frame_from(data, size), decode_status);
#elif FUZZ_TARGET == 7
  round_trip<Emcy>(frame_from(data, size), decode_emcy);
#elif FUZZ_TARGET == 8
  // A stream of frames (each: 3 header bytes + payload) into one supervisor, timestamps advancing.
  static const CanLinkConfig config = [] {
    CanLinkConfig c;
    c.node_ids = {1, 2, 3, 127};
    c.coils = {{1, 0}, {2, 0}, {3, 15}, {127, 1}};
    c.controller_node_id = 0x7E;
    return c;
  }();
  DriverSupervisor sup(config);
  std::int64_t t = 0;
  while (size >= 3) {
    const Frame f = frame_from(data, size);
    sup.on_frame(f, t);
    t += 1'000'000;
    const std::size_t used = 3 + static_cast<std::size_t>(f.len);
    data += used;
    size -= used;
  }
  const auto& r = sup.update(t);
  if (r.e2e_rejected + r.rx_unknown > sup.counters().frames) __builtin_trap();
#elif FUZZ_TARGET == 9
  std::uint8_t payload[8] = {};
  std::uint32_t id = 0;
  if (size >= 4) std::memcpy(&id, data, 4);
  if (size > 4) std::memcpy(payload, data + 4, size - 4 < 8 ? size - 4 : 8);
  (void)decode_error_frame(id, payload);
#elif FUZZ_TARGET == 10
  const auto f = parse_candump(std::string_view(reinterpret_cast<const char*>(data), size));
  if (f && f->len > (f->fd ? kFdMaxLen : kClassicMaxLen)) __builtin_trap();
#else
#error "FUZZ_TARGET must select a decoder"
#endif
  return 0;
}
