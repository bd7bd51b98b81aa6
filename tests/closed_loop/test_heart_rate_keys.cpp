// The heart-rate and harmonic keys of [sim.flow] (control/flow.hpp): read into the plant's flow profile,
// eq. 29 exactly when absent, and refused by name when out of range or inconsistent with the run.
#include "firmware/sim/scenario.hpp"
#include "firmware/config/config_reader.hpp"
#include "tests/support/config_error.hpp"
#include "tests/support/scenario_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

namespace ema::testing {
namespace {

namespace fs = std::filesystem;

/// Path of a scenario that is the shipped 1-axis one (20 s, eq. 29) plus the given [sim.flow] lines.
std::string with_flow(const std::string& lines) {
  return scenario_with(EMA_CONFIG_DIR, "feasible_eq29_1d.toml", "sim.flow", lines);
}

std::string refusal(const std::string& lines) {
  const std::string path = with_flow(lines);
  const std::string e = config_error(path);
  fs::remove(path);
  return e;
}

TEST(HeartRateKeys, KeysReachTheFlowProfile) {
  const std::string path = with_flow(
      "pulse_frequency_hz = 1.2\nrate_drift_hz_per_s = 0.01\nbeat_variability = 0.04\nbeat_seed = 9\n"
      "harmonics = [0.3, 0.1]\nharmonic_phases_rad = [0.5, -1.0]\n");
  const firmware::Scenario c = firmware::load_scenario(path);
  fs::remove(path);
  const control::FlowProfile& f = c.sim.flow;
  EXPECT_EQ(f.pulse_frequency_hz, 1.2);
  EXPECT_EQ(f.rate_drift_hz_per_s, 0.01);
  EXPECT_EQ(f.beat_variability, 0.04);
  EXPECT_EQ(f.beat_seed, 9u);
  EXPECT_EQ(f.harmonic_amplitude, (std::array<double, control::kMaxFlowHarmonics>{0.3, 0.1, 0.0, 0.0}));
  EXPECT_EQ(f.harmonic_phase_rad, (std::array<double, control::kMaxFlowHarmonics>{0.5, -1.0, 0.0, 0.0}));
}

TEST(HeartRateKeys, WithoutTheKeysTheFlowIsEquation29) {
  const std::string path = with_flow("");
  const firmware::Scenario c = firmware::load_scenario(path);
  fs::remove(path);
  const control::FlowProfile& f = c.sim.flow;
  EXPECT_EQ(f.rate_drift_hz_per_s, 0.0);
  EXPECT_EQ(f.beat_variability, 0.0);
  EXPECT_EQ(f.harmonic_amplitude, (std::array<double, control::kMaxFlowHarmonics>{}));
  // eq. 29 at v0 = 3 mm/s: the same double as the formula (control/flow.hpp keeps its expression)
  EXPECT_EQ(f.velocity_mps(0.3), 0.003 * (1.0 + 1.15 * std::sin(2.0 * std::numbers::pi * 1.0 * 0.3)));
}

TEST(HeartRateKeys, RateOutsideTheHeartsRangeIsRefusedNamingTheKey) {
  const std::string e = refusal("pulse_frequency_hz = 2.5\n");
  EXPECT_NE(e.find("sim.flow.pulse_frequency_hz = 2.5: out of range, allowed [0.8, 2]"), std::string::npos) << e;
}

TEST(HeartRateKeys, DriftLeavingTheRangeWithinTheRunIsRefusedWithTheRateItReaches) {
  // 1.5 Hz + 0.04 Hz/s x 20 s = 2.3 Hz at the end of the run, beyond 2 Hz.
  const std::string e = refusal("pulse_frequency_hz = 1.5\nrate_drift_hz_per_s = 0.04\n");
  EXPECT_NE(e.find("sim.flow.rate_drift_hz_per_s = 0.04 Hz/s: from pulse_frequency_hz = 1.5 Hz the heart rate reaches 2.3"),
            std::string::npos) << e;
  EXPECT_NE(e.find("at sim.duration_s = 20 s, outside the allowed [0.8, 2] Hz"), std::string::npos) << e;
}

TEST(HeartRateKeys, VariabilityThatWouldPushABeatBeyondTheRangeIsRefused) {
  // At 1.9 Hz, eps = 0.1 lets a beat last 1 - 2 eps = 0.8 nominal beats: 1.9 / 0.8 = 2.375 Hz.
  const std::string e = refusal("pulse_frequency_hz = 1.9\nbeat_variability = 0.1\n");
  EXPECT_NE(e.find("sim.flow.beat_variability = 0.1: beats of the run would range over"), std::string::npos) << e;
  EXPECT_NE(e.find(".. 2.37 Hz"), std::string::npos) << e;  // 3 significant digits
}

TEST(HeartRateKeys, VariabilityAboveItsLimitIsRefused) {
  const std::string e = refusal("beat_variability = 0.3\n");
  EXPECT_NE(e.find("sim.flow.beat_variability = 0.3: out of range, allowed [0, 0.1]"), std::string::npos) << e;
}

TEST(HeartRateKeys, PhasesMustMatchTheHarmonics) {
  const std::string without = refusal("harmonic_phases_rad = [0.5]\n");
  EXPECT_NE(without.find("sim.flow.harmonic_phases_rad has 1 entries: expected one per entry of sim.flow.harmonics (not given)"),
            std::string::npos) << without;
  const std::string mismatch = refusal("harmonics = [0.3, 0.1]\nharmonic_phases_rad = [0.5]\n");
  EXPECT_NE(mismatch.find("expected one per entry of sim.flow.harmonics (2 given)"), std::string::npos) << mismatch;
  const std::string many = refusal("harmonics = [0.1, 0.1, 0.1, 0.1, 0.1]\n");
  EXPECT_NE(many.find("sim.flow.harmonics has 5 entries, allowed 0..4"), std::string::npos) << many;
}

}  // namespace
}  // namespace ema::testing
