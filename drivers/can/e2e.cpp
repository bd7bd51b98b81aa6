#include "drivers/can/e2e.hpp"

namespace ema::drivers::can {

namespace {
constexpr std::uint8_t kPoly = 0x1D;
constexpr std::uint8_t kXor = 0xFF;  // both the initial value and the final XOR of SAE J1850
}  // namespace

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes, std::uint8_t crc_in) {
  // crc_in is a finished CRC (final XOR applied); 0x00 un-XORs to the initial register value 0xFF.
  auto reg = static_cast<std::uint8_t>(crc_in ^ kXor);
  for (const std::uint8_t b : bytes) {
    reg = static_cast<std::uint8_t>(reg ^ b);
    for (int bit = 0; bit < 8; ++bit) {
      reg = (reg & 0x80U) != 0 ? static_cast<std::uint8_t>((reg << 1) ^ kPoly)
                               : static_cast<std::uint8_t>(reg << 1);
    }
  }
  return static_cast<std::uint8_t>(reg ^ kXor);
}

std::uint8_t e2e_crc(std::uint16_t data_id, std::span<const std::uint8_t> payload_without_crc) {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(data_id & 0xFFU),
                                    static_cast<std::uint8_t>(data_id >> 8)};
  const std::uint8_t crc = crc8_sae_j1850(id_bytes);
  return crc8_sae_j1850(payload_without_crc, crc);
}

void e2e_protect(std::span<std::uint8_t> payload, std::uint16_t data_id, std::uint8_t counter) {
  const std::size_t n = payload.size();
  payload[n - 2] = static_cast<std::uint8_t>((payload[n - 2] & 0xF0U) | (counter & 0x0FU));
  payload[n - 1] = e2e_crc(data_id, payload.first(n - 1));
}

bool e2e_crc_ok(std::span<const std::uint8_t> payload, std::uint16_t data_id) {
  const std::size_t n = payload.size();
  if (n < kE2eTrailerLen) return false;
  return payload[n - 1] == e2e_crc(data_id, payload.first(n - 1));
}

const char* to_string(E2eStatus s) {
  switch (s) {
    case E2eStatus::kOk: return "OK";
    case E2eStatus::kRepeated: return "REPEATED";
    case E2eStatus::kWrongSequence: return "WRONGSEQUENCE";
    case E2eStatus::kWrongCrc: return "WRONGCRC";
    case E2eStatus::kNoNewData: return "NONEWDATA";
  }
  return "?";
}

E2eStatus E2eReceiver::check(bool crc_ok, std::uint8_t counter) {
  if (!crc_ok) return E2eStatus::kWrongCrc;
  if (counter >= kE2eCounterModulo) return E2eStatus::kWrongSequence;
  if (!has_last_) {
    has_last_ = true;
    last_counter_ = counter;
    missed_cycles_ = 0;
    return E2eStatus::kOk;
  }
  const auto delta =
      static_cast<std::uint8_t>((counter + kE2eCounterModulo - last_counter_) % kE2eCounterModulo);
  if (delta == 0) return E2eStatus::kRepeated;
  const unsigned allowed = static_cast<unsigned>(max_delta_) + missed_cycles_;
  last_counter_ = counter;  // resynchronise on wrong sequence too
  if (delta > allowed) {
    missed_cycles_ = 0;
    return E2eStatus::kWrongSequence;
  }
  lost_ += static_cast<std::uint64_t>(delta - 1U);
  missed_cycles_ = 0;
  return E2eStatus::kOk;
}

E2eStatus E2eReceiver::no_new_data() {
  // Saturate well below the modulo: a delta can never exceed 14 anyway.
  if (missed_cycles_ < kE2eCounterModulo) ++missed_cycles_;
  return E2eStatus::kNoNewData;
}

void E2eReceiver::reset() {
  has_last_ = false;
  missed_cycles_ = 0;
  last_counter_ = 0;
}

}  // namespace ema::drivers::can
