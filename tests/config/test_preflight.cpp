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

TEST(Preflight, ATrackerTooSlowForTheStarvationWindowIsRefusedNamingTheWindow) {
  // config/base.toml tells the estimator 100 Hz and 30 ms: starvation 3 / 100 + 0.03 = 60 ms (derived).
  // A 15 Hz tracker at the base's latency leaves its newest capture 1 / 15 + latency >= 67 ms old.
  const std::string e = refusal("rate", "[sim.sensor]\nrate_hz = 15\n");
  EXPECT_TRUE(has(e, "sim.sensor.rate_hz = 15 Hz")) << e;
  EXPECT_TRUE(has(e, "estimator.starvation_s = 0.06 s")) << e;
  EXPECT_TRUE(has(e, "estimator.measurement_rate_hz = 100 Hz")) << e;
}

TEST(Preflight, AFasterTrackerThanTheEstimatorIsToldIsAccepted) {
  // 200 Hz against 100 Hz told: frames come more often than the limits expect, which starves nothing.
  EXPECT_EQ(refusal("rate_fast", "[sim.sensor]\nrate_hz = 200\n"), "");
}

TEST(Preflight, AStarvationWindowShorterThanAFramePlusTheLatencyIsRefused) {
  // One period plus the largest latency: 0.01 + 0.03 = 0.04 s; 0.02 s would starve a healthy tracker.
  const std::string e = refusal("starve", "[estimator]\nstarvation_s = 0.02\n");
  EXPECT_TRUE(has(e, "estimator.starvation_s = 0.02 s: must exceed one tracker period plus max_latency_s")) << e;
}

TEST(Preflight, ANoiseThatGatesFramesIntoDivergenceWithinTheRunIsRefused) {
  // 10x the declared 10 um: 74 % of frames beyond the gate; five in a row within about 0.1 s.
  const std::string e = refusal("noise", "[sim.sensor]\nnoise_sigma_m = 100e-6\n");
  EXPECT_TRUE(has(e, "sim.sensor.noise_sigma_m = 1e-04 m against estimator.measurement_sigma_m = 1e-05 m")) << e;
}

TEST(Preflight, ATrackerRateWithinTenPercentOfTheEstimatorsIsAccepted) {
  EXPECT_EQ(refusal("rate_ok", "[sim.sensor]\nrate_hz = 105\n"), "");  // 5 % off
}

TEST(Preflight, ALatencyBeyondWhatTheEstimatorReplaysIsRefusedNamingBoth) {
  // config/base.toml: max_latency_s = 0.030 at 100 Hz and 1 kHz: history ceil(0.05 x 1000) + 4 = 54
  // cycles, of which 52 replay a frame's capture: 0.052 s.
  const std::string e = refusal("latency", "[sim.sensor]\nlatency_s = 0.06\n");
  EXPECT_TRUE(has(e, "sim.sensor.latency_s = 0.06 s exceeds the 0.052 s the estimator's history replays")) << e;
  EXPECT_TRUE(has(e, "estimator.max_latency_s = 0.03 s")) << e;
}

TEST(Preflight, ALatencyWithinTheHistorysMarginIsAccepted) {
  // 0.04 s > max_latency_s = 0.03 s but within the 0.052 s replayed: a warning, not a refusal.
  EXPECT_EQ(refusal("latency_margin", "[sim.sensor]\nlatency_s = 0.04\n"), "");
}

TEST(Preflight, AStartOutsideTheWorkspaceIsRefusedNamingThePositionAndTheBox) {
  // feasible_eq29_1d starts at 0 m; a box of [1, 10] mm does not hold it.
  const std::string e =
      refusal("start", "[supervisor]\nworkspace_min_m = [0.001]\nworkspace_max_m = [0.01]\n");
  EXPECT_TRUE(has(e, "sim.initial_position_m = [0] 0: outside the workspace [0.001, 0.01]")) << e;
}

}  // namespace
}  // namespace ema::testing
