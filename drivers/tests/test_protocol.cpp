// Frame layouts and the encoders/decoders of both directions.
#include "drivers/can/protocol.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace ema::drivers::can {
namespace {

TEST(drivers_Protocol, SetpointGroupPacksFour12BitCurrentsLittleEndian) {
  // Slots (1, -1, 2047, -2047) as 12-bit two's complement: 0x001, 0xFFF, 0x7FF, 0x801.
  // Pair (0x001, 0xFFF): byte0 = 0x01, byte1 = 0x0 | (0xF << 4) = 0xF0, byte2 = 0xFFF >> 4 = 0xFF.
  // Pair (0x7FF, 0x801): byte3 = 0xFF, byte4 = 0x7 | (0x1 << 4) = 0x17, byte5 = 0x801 >> 4 = 0x80.
  SetpointGroup m;
  m.group = 2;
  m.current_counts = {1, -1, 2047, -2047};
  m.counter = 6;
  const Frame f = encode(m);
  EXPECT_EQ(f.id, 0x202U);
  EXPECT_EQ(f.len, 8);
  EXPECT_FALSE(f.fd);
  const std::array<std::uint8_t, 6> expected = {0x01, 0xF0, 0xFF, 0xFF, 0x17, 0x80};
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(f.data[i], expected[i]) << "byte " << i;
  EXPECT_EQ(f.data[6], 0x06);  // counter, reserved high nibble zero
  EXPECT_TRUE(e2e_crc_ok({f.data.data(), f.len}, 0xE202));
}

TEST(drivers_Protocol, SetpointGroupRoundTrips) {
  SetpointGroup m;
  m.group = 4;
  m.current_counts = {-2047, 0, 1234, -5};
  m.counter = 14;
  const auto d = decode_setpoint_group(encode(m));
  ASSERT_TRUE(d.ok()) << to_string(d.error);
  EXPECT_EQ(d.message.group, 4);
  EXPECT_EQ(d.message.current_counts, m.current_counts);
  EXPECT_EQ(d.message.counter, 14);
}

TEST(drivers_Protocol, SetpointEncoderSaturatesOutOfRangeCounts) {
  SetpointGroup m;
  m.current_counts = {3000, -3000, 0, 0};
  const auto d = decode_setpoint_group(encode(m));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.message.current_counts[0], kSetpointMaxCounts);
  EXPECT_EQ(d.message.current_counts[1], kSetpointMinCounts);
}

TEST(drivers_Protocol, SetpointValueMinus2048IsRejected) {
  // -2048 (raw 0x800) is outside the symmetric range and is never sent by an encoder.
  SetpointGroup m;
  Frame f = encode(m);
  f.data[0] = 0x00;
  f.data[1] = 0x08;
  e2e_protect({f.data.data(), f.len}, e2e_data_id(f.id), 0);
  EXPECT_EQ(decode_setpoint_group(f).error, DecodeError::kBadValue);
}

TEST(drivers_Protocol, SetpointFdCarriesSixteenCurrentsIn32Bytes) {
  SetpointFd m;
  for (int k = 0; k < kMaxCoils; ++k) m.current_counts[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(100 * k - 700);
  m.counter = 9;
  const Frame f = encode(m);
  EXPECT_EQ(f.id, 0x200U);
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.len, 32);
  for (std::size_t i = 24; i < 30; ++i) EXPECT_EQ(f.data[i], 0) << "reserved byte " << i;
  const auto d = decode_setpoint_fd(f);
  ASSERT_TRUE(d.ok()) << to_string(d.error);
  EXPECT_EQ(d.message.current_counts, m.current_counts);
  EXPECT_EQ(d.message.counter, 9);
}

TEST(drivers_Protocol, SetpointFdSentAsClassicIsWrongFormat) {
  Frame f = encode(SetpointFd{});
  f.fd = false;
  EXPECT_EQ(decode_setpoint_fd(f).error, DecodeError::kWrongFormat);
}

TEST(drivers_Protocol, SyncCarriesTheCycleCounter) {
  const Frame f = encode(Sync{11});
  EXPECT_EQ(f.id, 0x080U);
  EXPECT_EQ(f.len, 1);
  EXPECT_EQ(f.data[0], 11);
  EXPECT_EQ(decode_sync(f).message.counter, 11);
}

TEST(drivers_Protocol, NmtFollowsCanopenLayout) {
  // CiA 301: identifier 0x000, byte 0 command specifier, byte 1 node ID (0 = all).
  const Frame f = encode(Nmt{NmtCommand::kResetNode, 5});
  EXPECT_EQ(f.id, 0x000U);
  EXPECT_EQ(f.len, 2);
  EXPECT_EQ(f.data[0], 0x81);
  EXPECT_EQ(f.data[1], 5);
  const auto d = decode_nmt(f);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.message.command, NmtCommand::kResetNode);
}

TEST(drivers_Protocol, NmtUnknownCommandIsBadValue) {
  Frame f = encode(Nmt{});
  f.data[0] = 0x03;
  EXPECT_EQ(decode_nmt(f).error, DecodeError::kBadValue);
}

TEST(drivers_Protocol, HeartbeatStartsWithTheCanopenStateByte) {
  const Frame f = encode(Heartbeat{3, NodeState::kOperational, 0x0120, 2});
  EXPECT_EQ(f.id, 0x703U);
  EXPECT_EQ(f.len, 5);
  EXPECT_EQ(f.data[0], 0x05);
  EXPECT_EQ(f.data[1], 0x20);
  EXPECT_EQ(f.data[2], 0x01);
  const auto d = decode_heartbeat(f);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.message.node_id, 3);
  EXPECT_EQ(d.message.error_flags, 0x0120);
  EXPECT_EQ(d.message.counter, 2);
}

TEST(drivers_Protocol, HeartbeatWithUndefinedStateIsBadValue) {
  Frame f = encode(Heartbeat{3, NodeState::kOperational, 0, 0});
  f.data[0] = 0x06;
  e2e_protect({f.data.data(), f.len}, e2e_data_id(f.id), 0);
  EXPECT_EQ(decode_heartbeat(f).error, DecodeError::kBadValue);
}

TEST(drivers_Protocol, StatusRoundTripsEveryField) {
  Status m;
  m.node_id = 16;
  m.channel = 3;
  m.current_counts = -12345;
  m.temperature_c = -20;
  m.error_flags = error_flag::kOverTemperature | error_flag::kDeEnergized;
  m.supply_counts = 192;  // 48 V at 0.25 V/count
  m.counter = 7;
  const Frame f = encode(m);
  EXPECT_EQ(f.id, 0x290U);
  EXPECT_EQ(f.data[6], 0x37);  // channel in the high nibble, counter in the low nibble
  const auto d = decode_status(f);
  ASSERT_TRUE(d.ok()) << to_string(d.error);
  EXPECT_EQ(d.message.node_id, 16);
  EXPECT_EQ(d.message.channel, 3);
  EXPECT_EQ(d.message.current_counts, -12345);
  EXPECT_EQ(d.message.temperature_c, -20);
  EXPECT_EQ(d.message.error_flags, m.error_flags);
  EXPECT_EQ(d.message.supply_counts, 192);
  EXPECT_EQ(d.message.counter, 7);
}

TEST(drivers_Protocol, EmcyKeepsCanopenCodeAndRegisterInBytes0To2) {
  Emcy m;
  m.node_id = 1;
  m.error_code = emcy_code::kOverCurrent;
  m.error_register = error_register::kGeneric | error_register::kCurrent;
  m.channel = 0;
  m.detail = 2100;
  const Frame f = encode(m);
  EXPECT_EQ(f.id, 0x081U);
  EXPECT_EQ(f.data[0], 0x10);
  EXPECT_EQ(f.data[1], 0x23);
  EXPECT_EQ(f.data[2], 0x03);
  const auto d = decode_emcy(f);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.message.error_code, emcy_code::kOverCurrent);
  EXPECT_EQ(d.message.detail, 2100);
}

TEST(drivers_Protocol, CorruptedPayloadIsWrongCrc) {
  Frame f = encode(Status{2, 0, 100, 30, 0, 200, 1});
  f.data[0] ^= 0x01;
  EXPECT_EQ(decode_status(f).error, DecodeError::kWrongCrc);
}

TEST(drivers_Protocol, FrameMovedToAnotherNodeIdentifierIsWrongCrc) {
  // The data ID comes from the identifier: node 2's status re-sent as node 3's fails the CRC.
  Frame f = encode(Status{2, 0, 100, 30, 0, 200, 1});
  f.id = status_id(3);
  EXPECT_EQ(decode_status(f).error, DecodeError::kWrongCrc);
}

TEST(drivers_Protocol, ShortFrameIsWrongLength) {
  Frame f = encode(Heartbeat{1, NodeState::kOperational, 0, 0});
  f.len = 1;  // a CANopen-only boot-up message
  EXPECT_EQ(decode_heartbeat(f).error, DecodeError::kWrongLength);
}

TEST(drivers_Protocol, DecoderGivenAnotherMessageIsWrongId) {
  EXPECT_EQ(decode_status(encode(Sync{})).error, DecodeError::kWrongId);
  EXPECT_EQ(decode_emcy(encode(Heartbeat{1, NodeState::kOperational, 0, 0})).error, DecodeError::kWrongId);
}

TEST(drivers_Protocol, ClassifyMapsTheCanopenRanges) {
  EXPECT_EQ(classify(0x000).kind, MessageKind::kNmt);
  EXPECT_EQ(classify(0x080).kind, MessageKind::kSync);
  EXPECT_EQ(classify(0x081).kind, MessageKind::kEmcy);
  EXPECT_EQ(classify(0x0FF).node_id, 127);
  EXPECT_EQ(classify(0x200).kind, MessageKind::kSetpointFd);
  EXPECT_EQ(classify(0x204).kind, MessageKind::kSetpointGroup);
  EXPECT_EQ(classify(0x205).kind, MessageKind::kUnknown);
  EXPECT_EQ(classify(0x285).node_id, 5);
  EXPECT_EQ(classify(0x77F).kind, MessageKind::kHeartbeat);
  EXPECT_EQ(classify(0x700).kind, MessageKind::kUnknown);
  EXPECT_EQ(classify(0x780).kind, MessageKind::kUnknown);
}

TEST(drivers_CurrentScale, RoundsToTheNearestCount) {
  // 1.234 A / 0.01 A = 123.4 counts -> 123; -0.016 A -> -1.6 -> -2.
  EXPECT_EQ(current_to_counts(1.234, 0.01), 123);
  EXPECT_EQ(current_to_counts(-0.016, 0.01), -2);
}

TEST(drivers_CurrentScale, SaturationOnlyEverReducesTheMagnitude) {
  bool clamped = false;
  for (const double a : {-100.0, -20.48, 20.48, 100.0}) {
    const std::int16_t c = current_to_counts(a, 0.01, &clamped);
    EXPECT_TRUE(clamped) << a;
    EXPECT_LE(std::abs(counts_to_current(c, 0.01)), std::abs(a)) << a;
  }
  EXPECT_EQ(current_to_counts(20.47, 0.01, &clamped), 2047);
  EXPECT_FALSE(clamped);
}

}  // namespace
}  // namespace ema::drivers::can
