// Keys for the tests of the authenticated datagram: the fixed test key of the fuzzer and its corpus
// (bytes 0x00, 0x01, ..., 0x1f; drivers/fuzz/make_position_corpus.py) and another one.
#pragma once

#include "drivers/udp/datagram_key.hpp"

#include <gtest/gtest.h>

#include <array>
#include <memory>

namespace ema::drivers::udp::testing {

/// The key whose bytes are first, first + 1, ..., first + 31.
inline std::shared_ptr<const DatagramKey> counting_key(std::uint8_t first = 0) {
  std::array<std::uint8_t, kKeyLen> b{};
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(first + i);
  auto r = DatagramKey::from_bytes(b);
  EXPECT_TRUE(r.key) << r.error;
  return std::shared_ptr<const DatagramKey>(std::move(r.key));
}

}  // namespace ema::drivers::udp::testing
