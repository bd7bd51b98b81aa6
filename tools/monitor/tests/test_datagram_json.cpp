// The JSON the page reads, from datagrams the controller's stream builds.
#include "tools/monitor/datagram_json.hpp"

#include "firmware/supervisor.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace tlm = ema::drivers::telemetry;

namespace {
tlm::Decoded decoded_sample() {
  tlm::TelemetrySample s;
  s.axes = 2;
  s.coils = 2;
  s.state = 5;
  s.fault_flags = ema::firmware::kFaultDriverEmergency | ema::firmware::kFaultPositionStale;
  s.y_m = {0.001, -0.25, 0.0};
  s.current_a = {1.5, -0.125};
  s.temperature_c = {std::numeric_limits<double>::quiet_NaN(), 41.0};
  std::array<std::uint8_t, tlm::kMaxDatagramLen> buf{};
  const std::size_t n = tlm::encode_sample({tlm::Kind::kSample, 3, 4, 2'500'000'000}, s, buf);
  return tlm::decode(std::span<const std::uint8_t>(buf.data(), n));
}
}  // namespace

TEST(DatagramJson, SampleCarriesItsAxesCoilsAndNames) {
  const std::string j = ema::monitor::to_json(decoded_sample());
  EXPECT_NE(j.find("\"type\":\"sample\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"t_s\":2.5"), std::string::npos) << j;
  EXPECT_NE(j.find("\"state_name\":\"fault\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"fault_names\":\"driver-emergency,position-stale\""), std::string::npos) << j;
  // Two axes and two coils carried: the arrays are cut to them; NaN (no reading) is null.
  EXPECT_NE(j.find("\"y_m\":[0.001,-0.25]"), std::string::npos) << j;
  EXPECT_NE(j.find("\"current_a\":[1.5,-0.125]"), std::string::npos) << j;
  EXPECT_NE(j.find("\"temperature_c\":[null,41]"), std::string::npos) << j;
}

TEST(DatagramJson, EventNamesItsStatesAndFaults) {
  std::array<std::uint8_t, tlm::kMaxDatagramLen> buf{};
  const tlm::TelemetryEvent e{tlm::EventType::kFault, 3, 5, ema::firmware::kFaultDriverEmergency,
                              ema::firmware::kFaultDriverEmergency};
  const std::size_t n = tlm::encode_event({tlm::Kind::kEvent, 3, 9, 0}, e, buf);
  const std::string j = ema::monitor::to_json(tlm::decode(std::span<const std::uint8_t>(buf.data(), n)));
  EXPECT_NE(j.find("\"event\":\"fault\",\"from\":\"tracking\",\"to\":\"fault\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"new_fault_names\":\"driver-emergency\""), std::string::npos) << j;
}
