// The telemetry datagram codec against docs/telemetry.md: lengths, round trips, and each rejection.
#include "drivers/telemetry/telemetry_datagram.hpp"
#include "drivers/udp/position_datagram.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace tlm = ema::drivers::telemetry;

namespace {

tlm::TelemetrySample two_axis_sample() {
  tlm::TelemetrySample s;
  s.axes = 2;
  s.coils = 4;
  s.state = 3;
  s.limited_by = 1;
  s.flags = tlm::kFlagSaturated | tlm::kFlagAuthorityOk;
  s.arm_blockers = 0;
  s.fault_flags = 0;
  s.y_m = {1e-3, -2e-3, 0.0};
  s.yd_m = {1.5e-3, -2.5e-3, 0.0};
  s.e_m = {0.5e-3, -0.5e-3, 0.0};
  s.u_tpm = {6e-3, -8e-3, 0.0};
  s.workspace_min_m = {-0.05, -0.05, 0.0};
  s.workspace_max_m = {0.05, 0.05, 0.0};
  s.gradient_cap_tpm = 1e-2;
  s.tracker_rate_hz = 100.0;
  s.tracker_latency_s = 0.0105;
  s.wake_p50_us = std::numeric_limits<double>::quiet_NaN();
  s.loop_cycles = 12345;
  for (int j = 0; j < 4; ++j) {
    s.current_a[static_cast<std::size_t>(j)] = 0.25 * j;
    s.current_limit_a[static_cast<std::size_t>(j)] = 5.0;
    s.temperature_c[static_cast<std::size_t>(j)] = 35.0 + j;
  }
  return s;
}

std::vector<std::uint8_t> encoded_sample(const tlm::TelemetrySample& s, const tlm::Header& h = {}) {
  std::array<std::uint8_t, tlm::kMaxDatagramLen> buf{};
  const std::size_t n = tlm::encode_sample(h, s, buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}

std::vector<std::uint8_t> encoded_event(const tlm::TelemetryEvent& e) {
  std::array<std::uint8_t, tlm::kMaxDatagramLen> buf{};
  const std::size_t n = tlm::encode_event({}, e, buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}

}  // namespace

TEST(TelemetryDatagram, SampleLengthIsHeaderPayloadAndCrc) {
  // docs/telemetry.md: 24 header bytes + 360 fixed payload bytes + 24 per coil + 4 CRC bytes.
  EXPECT_EQ(encoded_sample(two_axis_sample()).size(), 24U + 360U + 4U * 24U + 4U);
  EXPECT_EQ(tlm::kMaxDatagramLen, 24U + 360U + 16U * 24U + 4U);
}

TEST(TelemetryDatagram, SampleRoundTripsEveryField) {
  const tlm::TelemetrySample s = two_axis_sample();
  const tlm::Header h{tlm::Kind::kSample, 0xA5A5F00DU, 77, 1'234'567'890};
  const tlm::Decoded d = tlm::decode(encoded_sample(s, h));
  ASSERT_TRUE(d.ok()) << tlm::to_string(d.error);
  EXPECT_EQ(d.header.kind, tlm::Kind::kSample);
  EXPECT_EQ(d.header.session, h.session);
  EXPECT_EQ(d.header.sequence, h.sequence);
  EXPECT_EQ(d.header.t_ns, h.t_ns);
  EXPECT_EQ(d.sample.axes, 2);
  EXPECT_EQ(d.sample.coils, 4);
  EXPECT_EQ(d.sample.state, 3);
  EXPECT_EQ(d.sample.flags, s.flags);
  EXPECT_EQ(d.sample.y_m, s.y_m);
  EXPECT_EQ(d.sample.u_tpm, s.u_tpm);
  EXPECT_EQ(d.sample.workspace_max_m, s.workspace_max_m);
  EXPECT_EQ(d.sample.gradient_cap_tpm, s.gradient_cap_tpm);
  EXPECT_EQ(d.sample.tracker_latency_s, s.tracker_latency_s);
  EXPECT_TRUE(std::isnan(d.sample.wake_p50_us));  // "not paced" travels as NaN
  EXPECT_EQ(d.sample.loop_cycles, s.loop_cycles);
  EXPECT_EQ(d.sample.current_a, s.current_a);
  EXPECT_EQ(d.sample.temperature_c, s.temperature_c);
}

TEST(TelemetryDatagram, EventRoundTrips) {
  const tlm::TelemetryEvent e{tlm::EventType::kFault, 3, 5, 0x12, 0x10};
  const tlm::Decoded d = tlm::decode(encoded_event(e));
  ASSERT_TRUE(d.ok()) << tlm::to_string(d.error);
  EXPECT_EQ(d.header.kind, tlm::Kind::kEvent);
  EXPECT_EQ(d.event.type, tlm::EventType::kFault);
  EXPECT_EQ(d.event.from_state, 3);
  EXPECT_EQ(d.event.to_state, 5);
  EXPECT_EQ(d.event.fault_flags, 0x12U);
  EXPECT_EQ(d.event.new_faults, 0x10U);
  // 24 header bytes + 16 payload bytes + 4 CRC bytes.
  EXPECT_EQ(encoded_event(e).size(), 44U);
}

TEST(TelemetryDatagram, CrcIsIeeeOverEverythingBeforeIt) {
  const auto b = encoded_sample(two_axis_sample());
  std::uint32_t crc = 0;
  std::memcpy(&crc, b.data() + b.size() - 4, 4);
  EXPECT_EQ(crc, ema::drivers::udp::crc32_ieee(std::span<const std::uint8_t>(b.data(), b.size() - 4)));
}

TEST(TelemetryDatagram, RejectsTruncatedAndPaddedDatagrams) {
  auto b = encoded_sample(two_axis_sample());
  EXPECT_EQ(tlm::decode(std::span<const std::uint8_t>(b.data(), 27)).error, tlm::DecodeError::kWrongLength);
  EXPECT_EQ(tlm::decode(std::span<const std::uint8_t>(b.data(), b.size() - 1)).error, tlm::DecodeError::kWrongLength);
  b.push_back(0);
  EXPECT_EQ(tlm::decode(b).error, tlm::DecodeError::kWrongLength);
}

TEST(TelemetryDatagram, RejectsMagicVersionAndCorruption) {
  const auto good = encoded_sample(two_axis_sample());
  auto b = good;
  b[0] ^= 1;
  EXPECT_EQ(tlm::decode(b).error, tlm::DecodeError::kWrongMagic);
  b = good;
  b[4] = 2;
  EXPECT_EQ(tlm::decode(b).error, tlm::DecodeError::kWrongVersion);
  b = good;
  b[100] ^= 0x40;  // a bit of y_m flipped on the way
  EXPECT_EQ(tlm::decode(b).error, tlm::DecodeError::kWrongCrc);
}

TEST(TelemetryDatagram, RejectsFieldsOutOfRangeBehindAValidCrc) {
  const auto good = encoded_sample(two_axis_sample());
  const auto with = [&good](std::size_t off, std::uint8_t v) {
    auto b = good;
    b[off] = v;
    tlm::fix_crc(b);
    return tlm::decode(b).error;
  };
  // Payload offsets (docs/telemetry.md) after the 24-byte header.
  EXPECT_EQ(with(5, 9), tlm::DecodeError::kWrongKind);
  EXPECT_EQ(with(24 + 0, 0), tlm::DecodeError::kBadValue);   // axes 0
  EXPECT_EQ(with(24 + 0, 4), tlm::DecodeError::kBadValue);   // axes 4
  EXPECT_EQ(with(24 + 1, 5), tlm::DecodeError::kWrongPayload);  // 5 coils in a 4-coil payload
  EXPECT_EQ(with(24 + 1, 17), tlm::DecodeError::kBadValue);  // coils beyond 16
  EXPECT_EQ(with(24 + 2, 7), tlm::DecodeError::kBadValue);   // state beyond shutdown (6)
  EXPECT_EQ(with(24 + 3, 4), tlm::DecodeError::kBadValue);   // an unknown limited_by bit
  EXPECT_EQ(with(24 + 4, 0x10), tlm::DecodeError::kBadValue);  // an unknown flag
  EXPECT_EQ(with(24 + 6, 1), tlm::DecodeError::kBadValue);   // reserved
}

TEST(TelemetryDatagram, RejectsEventsOutOfRange) {
  const auto good = encoded_event({tlm::EventType::kStateChange, 2, 3, 0, 0});
  const auto with = [&good](std::size_t off, std::uint8_t v) {
    auto b = good;
    b[off] = v;
    tlm::fix_crc(b);
    return tlm::decode(b).error;
  };
  EXPECT_EQ(with(24 + 0, 0), tlm::DecodeError::kBadValue);  // type 0
  EXPECT_EQ(with(24 + 0, 4), tlm::DecodeError::kBadValue);  // type 4
  EXPECT_EQ(with(24 + 1, 255), tlm::DecodeError::kNone);    // from 255: the session's first cycle
  EXPECT_EQ(with(24 + 1, 7), tlm::DecodeError::kBadValue);
  EXPECT_EQ(with(24 + 2, 255), tlm::DecodeError::kBadValue);  // a cycle always ends in a state
  EXPECT_EQ(with(24 + 8, 1), tlm::DecodeError::kBadValue);  // a new fault that is not latched
  EXPECT_EQ(with(6, 17), tlm::DecodeError::kWrongLength);   // payload_len no longer matches the size
}
