// libFuzzer targets for every frame decoder of the coil protocol and for the receive-side supervision.
// One source, one target per decoder: FUZZ_TARGET selects which (see CMakeLists.txt).
//
// Input layout (can_fuzz_input.hpp): a frame target takes a mode byte and one frame, the supervisor a mode
// byte and a stream of frames. The E2E CRC would reject nearly every mutated payload before its fields are
// looked at, so mode bit 0 makes the harness rewrite the CRC of protected frames and, for the supervisor,
// bit 1 puts the alive counters of each identifier in sequence and bits 2 and 3 start the supervisor as
// the controller does (expect_start, expect_restart); an input without them exercises the rejections.
// The error-frame target takes the error class (4 bytes, little-endian) and 8 data bytes, the
// candump target a line of text. Besides "no crash, no UB", every frame target checks that a frame the
// decoder accepts decodes the same after re-encoding.
#include "drivers/can/candump.hpp"
#include "drivers/can/driver_supervisor.hpp"
#include "drivers/can/protocol.hpp"
#include "drivers/can/socketcan.hpp"
#include "drivers/fuzz/can_fuzz_input.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace {

using namespace ema::drivers::can;
using namespace ema::drivers::can::fuzz;

// The frame of a frame target's input, its CRC rewritten when the mode byte asks for it.
[[maybe_unused]] Frame frame_from(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return Frame{};
  Frame f = take_frame(data + 1, size - 1).frame;
  if ((data[0] & kFixCrc) != 0 && e2e_protected(f)) fix_crc(f);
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
  // A stream of frames into one supervisor, 1 ms apart.
  static const CanLinkConfig config = [] {
    CanLinkConfig c;
    c.node_ids = {1, 2, 3, 127};
    c.coils = {{1, 0}, {2, 0}, {3, 15}, {127, 1}};
    c.controller_node_id = 0x7E;
    return c;
  }();
  DriverSupervisor sup(config);
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  if ((mode & kExpectStart) != 0) sup.expect_start();
  if ((mode & kExpectRestart) != 0) sup.expect_restart();
  std::array<std::uint8_t, 0x800> next_counter{};  // per identifier, for kFixCounter
  std::int64_t t = 0;
  while (size >= kFrameHeaderLen) {
    TakenFrame taken = take_frame(data, size);
    Frame& f = taken.frame;
    if (e2e_protected(f)) {
      if ((mode & kFixCounter) != 0) {
        set_counter(f, next_counter[f.id]);
        next_counter[f.id] = e2e_next_counter(next_counter[f.id]);
      }
      if ((mode & kFixCrc) != 0) fix_crc(f);
    }
    sup.on_frame(f, t);
    t += 1'000'000;
    data += taken.used;
    size -= taken.used;
  }
  const auto& r = sup.update(t);
  if (r.e2e_rejected + r.rx_unknown > sup.counters().frames) __builtin_trap();
  // Start and reset requests name configured nodes only (bit i: node index i).
  const std::uint32_t configured = (1U << config.node_ids.size()) - 1U;
  if ((sup.take_nodes_to_start() & ~configured) != 0 || (sup.take_nodes_to_reset() & ~configured) != 0)
    __builtin_trap();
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
