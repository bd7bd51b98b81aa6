// Pre-flight of a scenario: a simulated world that makes the controller's configuration impossible is
// refused at load (and so by --check-config) with both sides named, before anything runs.
#include "tests/support/config_error.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace ema::testing {
namespace {

std::string refusal(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/ema_preflight_" + name + "_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_1d.toml\"\n" << text;
  const std::string e = config_error(path);
  std::remove(path.c_str());
  return e;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Preflight, ATrackerSlowerThanTheEstimatorIsToldIsRefusedNamingBothRates) {
  // config/base.toml tells the estimator 100 Hz; a 30 Hz tracker is 70 % off, beyond the 10 % allowed.
  const std::string e = refusal("rate", "[sim.sensor]\nrate_hz = 30\n");
  EXPECT_TRUE(has(e, "sim.sensor.rate_hz = 30 Hz")) << e;
  EXPECT_TRUE(has(e, "estimator.measurement_rate_hz = 100 Hz")) << e;
}

TEST(Preflight, ATrackerRateWithinTenPercentOfTheEstimatorsIsAccepted) {
  EXPECT_EQ(refusal("rate_ok", "[sim.sensor]\nrate_hz = 105\n"), "");  // 5 % off
}

TEST(Preflight, ALatencyBeyondWhatTheEstimatorReplaysIsRefusedNamingBoth) {
  // config/base.toml: estimator.max_latency_s = 0.030.
  const std::string e = refusal("latency", "[sim.sensor]\nlatency_s = 0.04\n");
  EXPECT_TRUE(has(e, "sim.sensor.latency_s = 0.04 s exceeds estimator.max_latency_s = 0.03 s")) << e;
}

TEST(Preflight, AStartOutsideTheWorkspaceIsRefusedNamingThePositionAndTheBox) {
  // feasible_eq29_1d starts at 0 m; a box of [1, 10] mm does not hold it.
  const std::string e =
      refusal("start", "[supervisor]\nworkspace_min_m = [0.001]\nworkspace_max_m = [0.01]\n");
  EXPECT_TRUE(has(e, "sim.initial_position_m = [0] 0: outside the workspace [0.001, 0.01]")) << e;
}

}  // namespace
}  // namespace ema::testing
