// End-to-end protection of setpoint, status, heartbeat and emergency frames.
//
// Profile: AUTOSAR E2E Profile 1 style, with the protection in a two-byte trailer at the end of the frame:
//   byte len-2, bits 0..3: alive counter 0..14 (15 is never sent, as in Profile 1)
//   byte len-2, bits 4..7: message-specific (zero unless the message defines it)
//   byte len-1: CRC-8/SAE-J1850 (polynomial 0x1D, initial value 0xFF, not reflected, final XOR 0xFF;
//               check value of "123456789" is 0x4B) over the data ID low byte, the data ID high byte and
//               payload bytes 0..len-2, so the 16-bit data ID is folded into the CRC without being sent.
// The data ID of a frame is 0xE000 + its CAN identifier: a frame built for another identifier, or by
// another protocol sharing an identifier, fails the CRC (misaddressing).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace ema::drivers::can {

inline constexpr std::uint8_t kE2eCounterModulo = 15;  ///< counters run 0..14 and wrap
inline constexpr std::size_t kE2eTrailerLen = 2;       ///< [bytes] counter byte + CRC byte

/// CRC-8/SAE-J1850 over bytes, continuing from crc_in (the default 0x00 starts a fresh CRC; the result
/// already has the final XOR applied, and is un-XORed when passed back as crc_in).
std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes, std::uint8_t crc_in = 0x00);

/// The data ID the protocol assigns to a CAN identifier.
constexpr std::uint16_t e2e_data_id(std::uint32_t can_id) {
  return static_cast<std::uint16_t>(0xE000U + (can_id & 0x7FFU));
}

/// CRC of a protected payload (all bytes but the last) under data_id.
std::uint8_t e2e_crc(std::uint16_t data_id, std::span<const std::uint8_t> payload_without_crc);

/// Writes counter (low nibble of byte len-2, keeping its high nibble) and the CRC (byte len-1).
/// payload.size() must be at least kE2eTrailerLen.
void e2e_protect(std::span<std::uint8_t> payload, std::uint16_t data_id, std::uint8_t counter);

/// True when the CRC byte of payload matches its content under data_id.
bool e2e_crc_ok(std::span<const std::uint8_t> payload, std::uint16_t data_id);

/// Counter of a protected payload.
inline std::uint8_t e2e_counter(std::span<const std::uint8_t> payload) {
  return static_cast<std::uint8_t>(payload[payload.size() - 2] & 0x0FU);
}

/// Next alive counter after c (0..14, wrapping).
constexpr std::uint8_t e2e_next_counter(std::uint8_t c) {
  return static_cast<std::uint8_t>((c + 1U) % kE2eCounterModulo);
}

/// Result of the receiver-side check of one reception (Profile 1 naming).
enum class E2eStatus : std::uint8_t {
  kOk,             ///< CRC good, counter advanced by 1..allowed delta: apply the data
  kRepeated,       ///< CRC good, same counter as the last accepted frame: not new, do not apply
  kWrongSequence,  ///< CRC good, counter jumped further than allowed (or is 15): do not apply
  kWrongCrc,       ///< CRC (or data ID) wrong: do not apply
  kNoNewData,      ///< nothing arrived in the receiver's cycle
};

const char* to_string(E2eStatus s);

/// Receiver-side state of one protected message stream (one CAN identifier from one sender).
///
/// The first frame with a good CRC after construction or reset() is accepted as kOk. A counter delta of
/// 1..max_delta_counter is kOk (delta - 1 frames were lost and are counted); each no_new_data() call widens
/// the allowed delta by one until the next kOk, so a receiver that checks every cycle is not surprised by
/// frames it already knows it missed. After kWrongSequence the receiver resynchronises on the received
/// counter: the next consecutive frame is kOk again. Pure and allocation-free.
class E2eReceiver {
 public:
  E2eReceiver() = default;
  explicit E2eReceiver(std::uint8_t max_delta_counter) : max_delta_(max_delta_counter) {}

  /// Checks one received frame given its CRC verdict and its counter.
  E2eStatus check(bool crc_ok, std::uint8_t counter);
  /// Records that the receiver's cycle passed with no frame of this stream.
  E2eStatus no_new_data();
  /// Forgets the history: the next good frame is accepted whatever its counter.
  void reset();

  std::uint64_t lost_frames() const { return lost_; }  ///< frames skipped inside accepted deltas

 private:
  std::uint8_t max_delta_ = 1;
  std::uint8_t missed_cycles_ = 0;
  bool has_last_ = false;
  std::uint8_t last_counter_ = 0;
  std::uint64_t lost_ = 0;
};

}  // namespace ema::drivers::can
