// Each pre-flight refusal is a true claim: the configuration it refuses, run past the check (the
// in-process simulation of the same scenario, mutated after loading), latches a fault within its first
// second, and the configuration on the right side of the same rule arms without one.
// (tests/verdicts/preflight_property_test.py checks the executable's side of the property.)
#include "firmware/sim/scenario.hpp"
#include "firmware/sim/sim_session.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace ema::testing {
namespace {

firmware::Scenario feasible_for_one_second() {
  firmware::Scenario c = firmware::load_scenario(std::string(EMA_CONFIG_DIR) + "/feasible_eq29_1d.toml");
  c.sim.duration_s = 1.0;
  return c;
}

bool faults_within_the_first_second(const firmware::Scenario& c) {
  const firmware::RunSummary s = firmware::run_simulation(c);
  EXPECT_GT(s.closed_loop_cycles, 0u) << "the run never armed: " << s.reason;
  return s.fault_flags != 0 && s.first_fault_s <= 1.0;
}

TEST(PreflightClaims, AsShippedTheRunArmsWithoutAFault) {
  EXPECT_FALSE(faults_within_the_first_second(feasible_for_one_second()));
}

TEST(PreflightClaims, ATrackerTooSlowForTheStarvationWindowFaults) {
  // Told 100 Hz with 30 ms largest latency: starvation window 3 / 100 + 0.03 = 60 ms. A 15 Hz tracker
  // with the scenario's latency (config/base.toml) delivers, just before each frame, a newest capture
  // 1 / 15 + latency >= 67 ms old: the estimator starves between frames.
  firmware::Scenario c = feasible_for_one_second();
  ASSERT_DOUBLE_EQ(c.kalman.measurement_rate_hz, 100.0);
  c.sim.sensor.rate_hz = 15.0;
  EXPECT_TRUE(faults_within_the_first_second(c));
}

TEST(PreflightClaims, ALatencyBeyondTheHistoryStarvesTheEstimator) {
  firmware::Scenario c = feasible_for_one_second();
  // The history holds history_capacity cycles at the loop rate: a frame older than that is never replayed.
  c.sim.sensor.latency_s = c.kalman.history_capacity / c.kalman.loop_rate_hz + 0.005;
  EXPECT_TRUE(faults_within_the_first_second(c));
}

TEST(PreflightClaims, ANoiseFarAboveTheDeclaredGatesTheTrackerIntoDivergence) {
  // 10x the declared 10 um: the 99.9 % gate of 10.83 becomes 0.108 on chi2(1), passed by 26 % of frames
  // only; five gated in a row come after about 13 frames (0.13 s at 100 Hz).
  firmware::Scenario c = feasible_for_one_second();
  c.sim.sensor.noise_sigma_m = 10.0 * c.kalman.measurement_sigma_m;
  EXPECT_TRUE(faults_within_the_first_second(c));
}

TEST(PreflightClaims, AStartOutsideTheWorkspaceNeverArms) {
  firmware::Scenario c = feasible_for_one_second();
  c.sim.initial_position_m[0] = c.supervisor.workspace_max_m[0] + 0.01;
  const firmware::RunSummary s = firmware::run_simulation(c);
  EXPECT_EQ(s.closed_loop_cycles, 0u);
}

TEST(PreflightClaims, ATrackerAsSlowAsDeclaredRunsOnTheDerivedLimits) {
  // 30 Hz with 30 ms latency, declared so: the limits derived from it (starvation 3 / 30 + 0.03 = 130 ms,
  // the prior's reach before the second frame) hold through acquisition. The fixed 50 ms starvation
  // window these replace faulted this scenario within its first 40 ms.
  const std::string path = "/tmp/ema_preflight_claims_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_1d.toml\"\n"
                      << "[estimator]\nmeasurement_rate_hz = 30\nmax_latency_s = 0.03\n"
                      << "[sim]\nduration_s = 1.0\n[sim.sensor]\nrate_hz = 30\nlatency_s = 0.03\n";
  const firmware::Scenario c = firmware::load_scenario(path);
  std::remove(path.c_str());
  EXPECT_NEAR(c.kalman.starvation_periods / c.kalman.measurement_rate_hz, 0.13, 1e-12);
  EXPECT_FALSE(faults_within_the_first_second(c));
}

}  // namespace
}  // namespace ema::testing
