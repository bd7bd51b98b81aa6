// The byte layout of the CAN fuzzers' inputs (fuzz_decoders.cpp), shared with the test that checks the
// committed seeds (drivers/tests/test_fuzz_corpus.cpp) and written by make_can_corpus.py; docs/fuzzing.md
// describes it.
//
// A frame is 3 header bytes and its payload: bytes 0..1 the identifier (11 bits, little-endian), byte 2
// bit 7 the FD flag and bits 0..6 the length (clamped to the format's maximum and to the bytes left),
// then that many payload bytes. A frame target's input is one mode byte and one frame; the supervisor's
// is one mode byte and a stream of frames.
#pragma once

#include "drivers/can/e2e.hpp"
#include "drivers/can/frame.hpp"
#include "drivers/can/protocol.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace ema::drivers::can::fuzz {

/// Mode byte bits: what the harness repairs in a mutated frame before decoding it.
inline constexpr std::uint8_t kFixCrc = 1U << 0;      ///< rewrite the E2E CRC of protected frames
inline constexpr std::uint8_t kFixCounter = 1U << 1;  ///< supervisor: alive counters in sequence per identifier
/// Supervisor: the controller's start-up before the stream, as CanCoilBus does it.
inline constexpr std::uint8_t kExpectStart = 1U << 2;    ///< DriverSupervisor::expect_start()
inline constexpr std::uint8_t kExpectRestart = 1U << 3;  ///< DriverSupervisor::expect_restart()

inline constexpr std::size_t kFrameHeaderLen = 3;  ///< [bytes] identifier (2) and FD flag + length (1)

/// One frame taken from the front of data; used: the bytes it took (0 when fewer than the header remain).
struct TakenFrame {
  Frame frame;
  std::size_t used = 0;
};

inline TakenFrame take_frame(const std::uint8_t* data, std::size_t size) {
  TakenFrame t;
  if (size < kFrameHeaderLen) return t;
  Frame& f = t.frame;
  f.id = static_cast<std::uint32_t>(data[0] | (data[1] << 8)) & 0x7FFU;
  f.fd = (data[2] & 0x80U) != 0;
  const std::size_t max = f.fd ? kFdMaxLen : kClassicMaxLen;
  std::size_t len = data[2] & 0x7FU;
  if (len > max) len = max;
  if (len > size - kFrameHeaderLen) len = size - kFrameHeaderLen;
  f.len = static_cast<std::uint8_t>(len);
  std::memcpy(f.data.data(), data + kFrameHeaderLen, len);
  t.used = kFrameHeaderLen + len;
  return t;
}

/// True for the identifiers whose frames carry the E2E trailer (docs/can-protocol.md, Identifiers).
inline bool e2e_protected(const Frame& f) {
  switch (classify(f.id).kind) {
    case MessageKind::kSetpointFd:
    case MessageKind::kSetpointGroup:
    case MessageKind::kStatus:
    case MessageKind::kHeartbeat:
    case MessageKind::kEmcy:
      return f.len >= kE2eTrailerLen;
    default:
      return false;
  }
}

/// Sets the alive counter of a protected frame (low nibble of byte len-2, the high nibble kept).
inline void set_counter(Frame& f, std::uint8_t counter) {
  std::uint8_t& b = f.data[f.len - kE2eTrailerLen];
  b = static_cast<std::uint8_t>((b & 0xF0U) | (counter & 0x0FU));
}

/// Rewrites the CRC byte of a protected frame over its content and identifier's data ID.
inline void fix_crc(Frame& f) {
  f.data[f.len - 1U] = e2e_crc(e2e_data_id(f.id), std::span<const std::uint8_t>(f.data.data(), f.len - 1U));
}

}  // namespace ema::drivers::can::fuzz
