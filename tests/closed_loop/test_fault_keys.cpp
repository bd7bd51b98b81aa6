// The fault injections of the closed-loop tests come from [sim.faults] in a scenario file: each key is read
// into the simulated HAL's configuration and range-checked like its neighbours.
#include "firmware/sim/scenario.hpp"
#include "firmware/config/config_reader.hpp"
#include "tests/support/config_error.hpp"
#include "tests/support/scenario_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

namespace ema::testing {
namespace {

namespace fs = std::filesystem;

/// Path of a scenario that is the shipped 1-axis one plus the given [sim.faults] lines.
std::string with_faults(const std::string& lines) {
  return scenario_with(EMA_CONFIG_DIR, "feasible_eq29_1d.toml", "sim.faults", lines);
}

TEST(FaultsConfig, InjectionKeysReachTheSimulatedHal) {
  const std::string path = with_faults(
      "estimate_non_finite_after_s = 2.5\nposition_non_finite_after_s = 3.5\n"
      "e2e_rejections_per_s = 40.0\ne2e_rejections_after_s = 4.5\ndriver_not_operational_after_s = 1.5\n");
  const firmware::Scenario c = firmware::load_scenario(path);
  fs::remove(path);
  EXPECT_EQ(c.sim.estimate_non_finite_after_s, 2.5);
  EXPECT_EQ(c.sim.sensor.non_finite_after_s, 3.5);
  EXPECT_EQ(c.sim.faults.e2e_rejections_per_s, 40.0);
  EXPECT_EQ(c.sim.faults.e2e_rejections_after_s, 4.5);
  EXPECT_EQ(c.sim.faults.not_operational_after_s, 1.5);
}

TEST(FaultsConfig, WithoutTheKeysNothingIsInjected) {
  const std::string path = with_faults("");
  const firmware::Scenario c = firmware::load_scenario(path);
  fs::remove(path);
  EXPECT_TRUE(std::isinf(c.sim.estimate_non_finite_after_s));
  EXPECT_TRUE(std::isinf(c.sim.sensor.non_finite_after_s));
  EXPECT_EQ(c.sim.faults.e2e_rejections_per_s, 0.0);
  EXPECT_TRUE(std::isinf(c.sim.faults.not_operational_after_s));
}

TEST(FaultsConfig, NegativeRejectionRateIsRefusedNamingTheKey) {
  const std::string path = with_faults("e2e_rejections_per_s = -1.5\n");
  const std::string e = config_error(path);
  fs::remove(path);
  EXPECT_NE(e.find("sim.faults.e2e_rejections_per_s = -1.5: out of range, allowed [0, "), std::string::npos) << e;
}

TEST(FaultsConfig, NegativeInjectionTimeIsRefusedNamingTheKey) {
  const std::string path = with_faults("position_non_finite_after_s = -2.0\n");
  const std::string e = config_error(path);
  fs::remove(path);
  EXPECT_NE(e.find("sim.faults.position_non_finite_after_s = -2: out of range, allowed [0, inf)"), std::string::npos)
      << e;
}

}  // namespace
}  // namespace ema::testing
