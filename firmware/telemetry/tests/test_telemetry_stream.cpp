// The telemetry stream built from the loop's records: decimation, events, sequence numbers and values
// (docs/telemetry.md), decoded with the codec a monitor uses.
#include "firmware/supervisor.hpp"
#include "firmware/telemetry/telemetry_publisher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace tlm = ema::drivers::telemetry;
using ema::firmware::ControllerConfig;
using ema::firmware::TelemetryStream;

namespace {

ControllerConfig two_axis_config() {
  ControllerConfig c;
  c.axes = 2;
  c.rate_hz = 1000.0;
  c.telemetry.rate_hz = 100.0;
  c.gradient_cap_tpm = 1e-2;
  c.current_limit_a = ema::control::CoilVector::Constant(4, 5.0);
  c.supervisor.workspace_min_m = ema::control::AxisVector::Constant(-0.05);
  c.supervisor.workspace_max_m = ema::control::AxisVector::Constant(0.05);
  return c;
}

ema::hal::TelemetryRecord record_at(std::int64_t cycle) {
  ema::hal::TelemetryRecord r;
  r.t_ns = cycle * 1'000'000;  // 1 kHz
  r.axes = 2;
  r.coils = 4;
  r.state = static_cast<std::uint8_t>(ema::firmware::SupervisorState::kTracking);
  r.measurements = static_cast<std::uint64_t>(cycle / 10);  // a 100 Hz tracker
  r.y_m[0] = 1e-6 * static_cast<double>(cycle);
  r.yd_m[1] = -2e-3;
  r.u_tpm[0] = 3e-3;
  r.current_a[2] = 1.25;
  return r;
}

struct Captured {
  std::vector<tlm::Decoded> datagrams;
  void operator()(std::span<const std::uint8_t> bytes, bool /*event*/) { datagrams.push_back(tlm::decode(bytes)); }
  std::vector<tlm::Decoded> of(tlm::Kind k) const {
    std::vector<tlm::Decoded> out;
    for (const auto& d : datagrams)
      if (d.header.kind == k) out.push_back(d);
    return out;
  }
};

}  // namespace

TEST(TelemetryStream, DecimatesTheLoopToTheConfiguredRate) {
  const ControllerConfig cfg = two_axis_config();
  TelemetryStream stream(cfg, 7);
  Captured cap;
  for (std::int64_t k = 0; k < 1000; ++k) stream.on_record(record_at(k), 0, std::nullopt, 0, cap);
  // 1 s of a 1 kHz loop at 100 Hz: one sample every 10 cycles, at t = 0, 10, ..., 990 ms.
  const auto samples = cap.of(tlm::Kind::kSample);
  ASSERT_EQ(samples.size(), 100U);
  for (std::size_t i = 0; i < samples.size(); ++i) EXPECT_EQ(samples[i].header.t_ns, static_cast<std::int64_t>(i) * 10'000'000);
}

TEST(TelemetryStream, SequenceNumbersCountEveryDatagramOfBothKinds) {
  const ControllerConfig cfg = two_axis_config();
  TelemetryStream stream(cfg, 7);
  Captured cap;
  for (std::int64_t k = 0; k < 50; ++k) stream.on_record(record_at(k), 0, std::nullopt, 0, cap);
  ASSERT_FALSE(cap.datagrams.empty());
  for (std::size_t i = 0; i < cap.datagrams.size(); ++i) {
    ASSERT_TRUE(cap.datagrams[i].ok());
    EXPECT_EQ(cap.datagrams[i].header.sequence, i);
    EXPECT_EQ(cap.datagrams[i].header.session, 7U);
  }
}

TEST(TelemetryStream, SendsEveryStateChangeFaultAndResetAsItHappens) {
  using ema::firmware::SupervisorState;
  const ControllerConfig cfg = two_axis_config();
  TelemetryStream stream(cfg, 1);
  Captured cap;
  auto r = record_at(0);
  r.state = static_cast<std::uint8_t>(SupervisorState::kIdle);
  stream.on_record(r, 0, std::nullopt, 0, cap);
  r = record_at(3);  // between two samples: an event is not decimated
  stream.on_record(r, 0, std::nullopt, 0, cap);
  r = record_at(4);
  r.state = static_cast<std::uint8_t>(SupervisorState::kFault);
  r.fault_flags = ema::firmware::kFaultDriverEmergency;
  stream.on_record(r, 0, std::nullopt, 0, cap);
  r = record_at(5);
  r.state = static_cast<std::uint8_t>(SupervisorState::kWaitingForDrivers);
  r.fault_flags = 0;
  stream.on_record(r, 0, std::nullopt, 0, cap);
  const auto ev = cap.of(tlm::Kind::kEvent);
  ASSERT_EQ(ev.size(), 6U);
  // The session's first cycle: from 255 to idle.
  EXPECT_EQ(ev[0].event.type, tlm::EventType::kStateChange);
  EXPECT_EQ(ev[0].event.from_state, 255);
  EXPECT_EQ(ev[0].event.to_state, 2);
  EXPECT_EQ(ev[1].event.from_state, 2);  // cycle 3: idle to tracking (record_at's state)
  EXPECT_EQ(ev[1].event.to_state, 3);
  EXPECT_EQ(ev[2].event.type, tlm::EventType::kStateChange);  // cycle 4: tracking to fault ...
  EXPECT_EQ(ev[2].event.to_state, 5);
  EXPECT_EQ(ev[3].event.type, tlm::EventType::kFault);  // ... with the emergency latched
  EXPECT_EQ(ev[3].event.new_faults, ema::firmware::kFaultDriverEmergency);
  EXPECT_EQ(ev[3].header.t_ns, 4'000'000);
  EXPECT_EQ(ev[4].event.to_state, 1);  // cycle 5: the reset, back to waiting for drivers
  EXPECT_EQ(ev[5].event.type, tlm::EventType::kReset);
  EXPECT_EQ(ev[5].event.fault_flags, 0U);
}

TEST(TelemetryStream, SampleCarriesTheRecordAndTheConfiguredLimits) {
  const ControllerConfig cfg = two_axis_config();
  TelemetryStream stream(cfg, 1);
  Captured cap;
  for (std::int64_t k = 0; k <= 1000; ++k) stream.on_record(record_at(k), 3, std::nullopt, 2, cap);
  const auto samples = cap.of(tlm::Kind::kSample);
  const tlm::TelemetrySample& s = samples.back().sample;  // t = 1000 ms
  EXPECT_EQ(samples.back().header.t_ns, 1'000'000'000);
  EXPECT_EQ(s.axes, 2);
  EXPECT_EQ(s.coils, 4);
  EXPECT_DOUBLE_EQ(s.y_m[0], 1e-6 * 1000.0);
  EXPECT_DOUBLE_EQ(s.yd_m[1], -2e-3);
  EXPECT_DOUBLE_EQ(s.u_tpm[0], 3e-3);
  EXPECT_DOUBLE_EQ(s.current_a[2], 1.25);
  EXPECT_DOUBLE_EQ(s.current_limit_a[3], 5.0);
  EXPECT_DOUBLE_EQ(s.gradient_cap_tpm, 1e-2);
  EXPECT_DOUBLE_EQ(s.workspace_max_m[1], 0.05);
  // 100 measurements (one every 10 cycles) over the 1 s window that closed at t = 1000 ms.
  EXPECT_DOUBLE_EQ(s.tracker_rate_hz, 100.0);
  EXPECT_EQ(s.ring_dropped, 3U);
  EXPECT_EQ(s.send_failed, 2U);
  // Without a CAN link nothing reports a temperature, and virtual time has no loop timing.
  EXPECT_TRUE(std::isnan(s.temperature_c[0]));
  EXPECT_TRUE(std::isnan(s.wake_p99_us));
  EXPECT_EQ(s.loop_cycles, 1001U);
}
