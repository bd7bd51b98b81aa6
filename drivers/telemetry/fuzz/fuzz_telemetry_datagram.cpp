// libFuzzer target for the telemetry datagram decoder and what ema-monitor does with an accepted one.
// The CRC-32 would reject almost every mutation before the fields are looked at, so the harness first
// rewrites the CRC of the mutated input (fix_crc); seeded with valid datagrams (corpus/, gen_corpus.py).
// Besides "no crash, no UB": an accepted datagram re-encodes to bytes that decode to the same fields.
#include "drivers/telemetry/telemetry_datagram.hpp"
#include "tools/monitor/datagram_json.hpp"

#include <cstdlib>
#include <cstring>
#include <vector>

namespace tlm = ema::drivers::telemetry;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check_round_trip(const tlm::Decoded& d) {
  std::array<std::uint8_t, tlm::kMaxDatagramLen> again{};
  const std::size_t n = d.header.kind == tlm::Kind::kSample ? tlm::encode_sample(d.header, d.sample, again)
                                                            : tlm::encode_event(d.header, d.event, again);
  const tlm::Decoded e = tlm::decode(std::span<const std::uint8_t>(again.data(), n));
  if (!e.ok() || e.header.sequence != d.header.sequence || e.header.session != d.header.session ||
      e.header.t_ns != d.header.t_ns || e.header.kind != d.header.kind)
    std::abort();
  if (d.header.kind == tlm::Kind::kEvent) {
    if (e.event.type != d.event.type || e.event.fault_flags != d.event.fault_flags ||
        e.event.new_faults != d.event.new_faults || e.event.to_state != d.event.to_state)
      std::abort();
    return;
  }
  const tlm::TelemetrySample &a = d.sample, &b = e.sample;
  if (a.axes != b.axes || a.coils != b.coils || a.state != b.state || a.fault_flags != b.fault_flags) std::abort();
  for (int k = 0; k < a.axes; ++k)
    if (!same_bits(a.y_m[static_cast<std::size_t>(k)], b.y_m[static_cast<std::size_t>(k)])) std::abort();
  for (int j = 0; j < a.coils; ++j)
    if (!same_bits(a.current_a[static_cast<std::size_t>(j)], b.current_a[static_cast<std::size_t>(j)])) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> bytes(data, data + size);
  // Half the inputs as they are (the CRC check itself), half with the CRC made valid (everything behind it).
  if (size > 0 && (data[0] & 1U) == 0) tlm::fix_crc(bytes);
  const tlm::Decoded d = tlm::decode(bytes);
  if (!d.ok()) return 0;
  check_round_trip(d);
  const std::string json = ema::monitor::to_json(d);
  if (json.empty() || json.front() != '{' || json.back() != '}') std::abort();
  return 0;
}
