// CRC-8/SAE-J1850 and the receiver-side E2E check.
#include "drivers/can/e2e.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string_view>

namespace ema::drivers::can {
namespace {

std::span<const std::uint8_t> bytes_of(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(drivers_Crc8, StandardCheckValueOf123456789) {
  // CRC-8/SAE-J1850 (width 8, poly 0x1D, init 0xFF, refin/refout false, xorout 0xFF): the catalogue
  // check value over the ASCII string "123456789" is 0x4B.
  EXPECT_EQ(crc8_sae_j1850(bytes_of("123456789")), 0x4B);
}

TEST(drivers_Crc8, EmptyInputGivesInitXorFinal) {
  // No data: the register keeps its initial 0xFF, the final XOR 0xFF makes it 0x00.
  EXPECT_EQ(crc8_sae_j1850({}), 0x00);
}

TEST(drivers_Crc8, ChainedCallsEqualOneCallOverTheConcatenation) {
  const std::uint8_t crc_123 = crc8_sae_j1850(bytes_of("123"));
  EXPECT_EQ(crc8_sae_j1850(bytes_of("456789"), crc_123), 0x4B);
}

TEST(drivers_E2eCrc, DataIdIsFoldedInBeforeThePayload) {
  // Data ID 0xE201 contributes its low byte 0x01 then its high byte 0xE2, ahead of the payload.
  const std::array<std::uint8_t, 9> concatenated = {0x01, 0xE2, 1, 2, 3, 4, 5, 6, 7};
  const std::array<std::uint8_t, 7> payload = {1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(e2e_crc(0xE201, payload), crc8_sae_j1850(concatenated));
}

TEST(drivers_E2eCrc, DataIdOfAnIdentifierIsE000PlusTheIdentifier) {
  EXPECT_EQ(e2e_data_id(0x201), 0xE201);
  EXPECT_EQ(e2e_data_id(0x77F), 0xE77F);
}

TEST(drivers_E2eCrc, SameBytesUnderAnotherDataIdFailTheCheck) {
  std::array<std::uint8_t, 8> frame = {1, 2, 3, 4, 5, 6, 0, 0};
  e2e_protect(frame, e2e_data_id(0x201), 3);
  EXPECT_TRUE(e2e_crc_ok(frame, e2e_data_id(0x201)));
  EXPECT_FALSE(e2e_crc_ok(frame, e2e_data_id(0x202)));
}

TEST(drivers_E2eCrc, EverySingleBitFlipIsDetected) {
  // A CRC whose generator has more than one term detects every single-bit error.
  std::array<std::uint8_t, 8> frame = {0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0x00, 0x00};
  e2e_protect(frame, 0xE203, 7);
  for (std::size_t bit = 0; bit < 64; ++bit) {
    auto corrupted = frame;
    corrupted[bit / 8] = static_cast<std::uint8_t>(corrupted[bit / 8] ^ (1U << (bit % 8)));
    EXPECT_FALSE(e2e_crc_ok(corrupted, 0xE203)) << "bit " << bit;
  }
}

TEST(drivers_E2eCrc, ProtectKeepsTheHighNibbleOfTheCounterByte) {
  std::array<std::uint8_t, 8> frame = {0, 0, 0, 0, 0, 0, 0xA0, 0};
  e2e_protect(frame, 0xE281, 5);
  EXPECT_EQ(frame[6], 0xA5);
  EXPECT_EQ(e2e_counter(frame), 5);
}

TEST(drivers_E2eCounter, WrapsFrom14To0) {
  // Profile 1 counters run 0..14; 15 is never produced.
  EXPECT_EQ(e2e_next_counter(13), 14);
  EXPECT_EQ(e2e_next_counter(14), 0);
}

TEST(drivers_E2eReceiver, FirstGoodFrameIsAccepted) {
  E2eReceiver rx;
  EXPECT_EQ(rx.check(true, 9), E2eStatus::kOk);
}

TEST(drivers_E2eReceiver, NextCounterIsOk) {
  E2eReceiver rx;
  rx.check(true, 3);
  EXPECT_EQ(rx.check(true, 4), E2eStatus::kOk);
}

TEST(drivers_E2eReceiver, SameCounterIsRepeated) {
  E2eReceiver rx;
  rx.check(true, 3);
  EXPECT_EQ(rx.check(true, 3), E2eStatus::kRepeated);
}

TEST(drivers_E2eReceiver, WrapFrom14To0IsOk) {
  E2eReceiver rx;
  rx.check(true, 14);
  EXPECT_EQ(rx.check(true, 0), E2eStatus::kOk);
}

TEST(drivers_E2eReceiver, JumpBeyondMaxDeltaIsWrongSequence) {
  E2eReceiver rx(1);
  rx.check(true, 3);
  EXPECT_EQ(rx.check(true, 5), E2eStatus::kWrongSequence);  // delta 2 > 1
}

TEST(drivers_E2eReceiver, CounterGoingBackIsWrongSequence) {
  // 5 -> 4 is a delta of (4 - 5) mod 15 = 14: an old frame re-inserted.
  E2eReceiver rx(2);
  rx.check(true, 5);
  EXPECT_EQ(rx.check(true, 4), E2eStatus::kWrongSequence);
}

TEST(drivers_E2eReceiver, ResynchronisesAfterWrongSequence) {
  E2eReceiver rx(1);
  rx.check(true, 3);
  rx.check(true, 8);
  EXPECT_EQ(rx.check(true, 9), E2eStatus::kOk);
}

TEST(drivers_E2eReceiver, DeltaWithinMaxDeltaIsOkAndCountsLostFrames) {
  E2eReceiver rx(3);
  rx.check(true, 0);
  EXPECT_EQ(rx.check(true, 3), E2eStatus::kOk);  // frames 1 and 2 lost
  EXPECT_EQ(rx.lost_frames(), 2U);
}

TEST(drivers_E2eReceiver, NoNewDataWidensTheAllowedDeltaOnce) {
  E2eReceiver rx(1);
  rx.check(true, 0);
  EXPECT_EQ(rx.no_new_data(), E2eStatus::kNoNewData);
  EXPECT_EQ(rx.check(true, 2), E2eStatus::kOk);             // one missed cycle explains delta 2
  EXPECT_EQ(rx.check(true, 4), E2eStatus::kWrongSequence);  // the widening was used up
}

TEST(drivers_E2eReceiver, BadCrcIsWrongCrcAndLeavesTheStateAlone) {
  E2eReceiver rx(1);
  rx.check(true, 3);
  EXPECT_EQ(rx.check(false, 4), E2eStatus::kWrongCrc);
  EXPECT_EQ(rx.check(true, 4), E2eStatus::kOk);
}

TEST(drivers_E2eReceiver, Counter15IsNeverValid) {
  E2eReceiver rx;
  EXPECT_EQ(rx.check(true, 15), E2eStatus::kWrongSequence);
}

TEST(drivers_E2eReceiver, ResetAcceptsAnyCounterAgain) {
  E2eReceiver rx(1);
  rx.check(true, 3);
  rx.reset();
  EXPECT_EQ(rx.check(true, 10), E2eStatus::kOk);
}

}  // namespace
}  // namespace ema::drivers::can
