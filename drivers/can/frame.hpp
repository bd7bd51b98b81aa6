// One CAN frame as the coil-driver protocol sees it, free of any OS header so that the codec can be
// used by the controller, the driver emulator, the tools and the fuzzers alike.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace ema::drivers::can {

inline constexpr std::size_t kClassicMaxLen = 8;  ///< [bytes] classic CAN payload
inline constexpr std::size_t kFdMaxLen = 64;      ///< [bytes] CAN FD payload

/// A frame with a standard (11-bit) identifier, classic or FD.
struct Frame {
  std::uint32_t id = 0;   ///< 11-bit identifier (no flags)
  std::uint8_t len = 0;   ///< [bytes] payload length: 0..8 classic, a CAN FD length up to 64 for FD
  bool fd = false;        ///< true for a CAN FD frame (sent with bit-rate switch)
  std::array<std::uint8_t, kFdMaxLen> data{};
};

}  // namespace ema::drivers::can
