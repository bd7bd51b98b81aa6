// The position datagram's checks as poll() runs them per datagram on the loop's thread: the version-1
// decode (CRC only), the version-2 decode whose tag verifies, and a forged one (valid CRC, wrong tag: the
// worst case of a flood, since the tag is checked in full whatever it holds). Reports ns per datagram and
// the heap allocations counted during the timed loop (must be 0). Times poll()'s cap of 64 per cycle
// bound what a flood costs the loop (docs/position-datagram.md).
#include "drivers/udp/position_datagram.hpp"
#include "tests/support/counting_new.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>

namespace ema::drivers::udp {
namespace {

std::unique_ptr<DatagramKey> key_from(std::uint8_t first) {
  std::array<std::uint8_t, kKeyLen> b{};
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(first + i);
  auto r = DatagramKey::from_bytes(b);
  if (!r.key) std::abort();
  return std::move(r.key);
}

PositionDatagram frame() {
  PositionDatagram d;
  d.axes = 3;
  d.sequence = 1;
  d.timestamp_ns = 1'000'000'000;
  d.position_m = {1e-3, -2e-3, 3e-3};
  return d;
}

void BM_DecodeVersion1(benchmark::State& state) {
  std::array<std::uint8_t, kDatagramLen> b{};
  encode(frame(), b);
  const long before = ema::testing::allocations();
  for (auto _ : state) benchmark::DoNotOptimize(decode(b).error);
  state.counters["allocations"] = static_cast<double>(ema::testing::allocations() - before);
}
BENCHMARK(BM_DecodeVersion1);

// forged = 0: signed with the receiver's key; 1: with another key (a forgery with a valid CRC).
void BM_DecodeVersion2(benchmark::State& state) {
  const auto key = key_from(0);
  const auto other = key_from(100);
  std::array<std::uint8_t, kDatagramMacLen> b{};
  encode(frame(), state.range(0) ? *other : *key, b);
  const DatagramError expected = state.range(0) ? DatagramError::kBadMac : DatagramError::kNone;
  const long before = ema::testing::allocations();
  for (auto _ : state) {
    const DatagramError e = decode(b, key.get()).error;
    if (e != expected) state.SkipWithError("unexpected decode result");
    benchmark::DoNotOptimize(e);
  }
  state.counters["allocations"] = static_cast<double>(ema::testing::allocations() - before);
}
BENCHMARK(BM_DecodeVersion2)->Arg(0)->Arg(1)->ArgName("forged");

}  // namespace
}  // namespace ema::drivers::udp
