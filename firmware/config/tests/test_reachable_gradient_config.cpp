// The authority follows the gradient the coils really reach: limits.max_speed_mps and max_accel_mps2 are
// refused above what the current limits allow, naming the numbers (firmware/config/config.cpp,
// control/authority.hpp).
#include "control/authority.hpp"
#include "firmware/config/config_reader.hpp"
#include "firmware/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace ema::firmware {
namespace {

// config/axes_1d.toml: A = [[2.5e-3, -2.5e-3]] T/m/A. A A^T = 2 (2.5e-3)^2 = 1.25e-5, so
// A+ = A^T / 1.25e-5 = [200, -200]^T A per T/m: along +-e0 each coil carries 200 A per T/m. With a limit
// L per coil the pair reaches L / 200 T/m; the shipped 5 A reach 0.025 T/m, beyond the 0.01 T/m cap.
//   L = 0.1 A  -> 0.1 / 200 = 5e-4 T/m, below the cap.
//   L = 0.01 A -> 0.01 / 200 = 5e-5 T/m.
// Authority at 5e-4 T/m (config/base.toml's plant: a1 = -9 mu / (2 R^2 rho) = -153.6 1/s,
// a5 = M / rho = 164 m/s^2 per T/m): Stokes drag alone balances a5 u at 164 * 5e-4 / 153.6 = 5.339e-4
// m/s, the quadratic terms a little less; the shipped max_speed_mps = 2e-3 is far above it.
// Acceleration at 5e-5 T/m: a5 u = 164 * 5e-5 = 8.2e-3 m/s^2, below the shipped max_accel_mps2 = 2e-2.

constexpr double kReach01 = 5e-4;   // [T/m] at 0.1 A
constexpr double kReach001 = 5e-5;  // [T/m] at 0.01 A

std::string scenario_with(const std::string& extra) {
  const std::string path = "/tmp/ema_reachable_config_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_1d.toml\"\n" << extra;
  return path;
}

/// The loader's error for the file, or "" when it loads.
std::string error_of(const std::string& path) {
  try {
    load_scenario(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ReachableGradientConfig, ShippedCoilsReachBeyondTheCapSoTheAuthorityIsTheCaps) {
  const Scenario c = load_scenario(std::string(EMA_CONFIG_DIR) + "/feasible_eq29_1d.toml");
  EXPECT_EQ(c.reachable_gradient_tpm, c.gradient_cap_tpm);
  EXPECT_FALSE(c.reachable.worst.current_limited());
  EXPECT_EQ(c.max_relative_speed_mps, control::max_relative_speed_mps(c.plant, c.gradient_cap_tpm));
  EXPECT_EQ(c.reachable.axis[0].positive.gradient_tpm, c.gradient_cap_tpm);
  EXPECT_EQ(c.reachable.axis[0].negative.gradient_tpm, c.gradient_cap_tpm);
}

TEST(ReachableGradientConfig, EveryShippedScenarioKeepsTheCapAsItsReach) {
  // The shipped layouts reach beyond the cap along every axis: their authority and ranges are unchanged.
  for (const char* f : {"feasible_eq29_1d.toml", "feasible_eq29_2d.toml", "feasible_eq29_3d.toml",
                        "feasible_waypoints_2d.toml", "seed_constant_flow_1d.toml", "seed_eq29_1d.toml",
                        "seed_eq30_1d.toml"}) {
    SCOPED_TRACE(f);
    const Scenario c = load_scenario(std::string(EMA_CONFIG_DIR) + "/" + f);
    EXPECT_EQ(c.reachable_gradient_tpm, c.gradient_cap_tpm);
    EXPECT_EQ(c.reachable.axes, c.axes);
    EXPECT_EQ(c.max_relative_speed_mps, control::max_relative_speed_mps(c.plant, c.gradient_cap_tpm));
  }
}

TEST(ReachableGradientConfig, LowCurrentLimitsRefuseTheShippedSpeedNamingTheNumbers) {
  const std::string path = scenario_with("[coils]\ncurrent_limit_a = [0.1, 0.1]\n");
  const std::string e = error_of(path);
  std::remove(path.c_str());
  const Scenario shipped = load_scenario(std::string(EMA_CONFIG_DIR) + "/feasible_eq29_1d.toml");
  const double allowed = control::max_relative_speed_mps(shipped.plant, kReach01);
  EXPECT_GT(allowed, 5.0e-4);   // a little below the Stokes-only 5.339e-4 m/s
  EXPECT_LT(allowed, 5.34e-4);
  EXPECT_NE(e.find("limits.max_speed_mps = 0.002: out of range, allowed (0, " + number_text(allowed).substr(0, 6)),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("]: the coils' current limits reach only 0.0005 T/m along axis 0 "
                   "(coil 0 at its 0.1 A limit; cap 0.01 T/m)"),
            std::string::npos)
      << e;
}

TEST(ReachableGradientConfig, WithTheSpeedLoweredItLoadsAndReportsTheReach) {
  const std::string path = scenario_with("[coils]\ncurrent_limit_a = [0.1, 0.1]\n[limits]\nmax_speed_mps = 5e-4\n");
  const Scenario c = load_scenario(path);
  std::remove(path.c_str());
  EXPECT_EQ(c.gradient_cap_tpm, 1e-2);  // the configured cap is kept as it was given
  EXPECT_NEAR(c.reachable_gradient_tpm, kReach01, kReach01 * 1e-12);
  EXPECT_NEAR(c.reachable.axis[0].positive.gradient_tpm, kReach01, kReach01 * 1e-12);
  EXPECT_NEAR(c.reachable.axis[0].negative.gradient_tpm, kReach01, kReach01 * 1e-12);
  EXPECT_TRUE(c.reachable.worst.current_limited());
  EXPECT_EQ(c.reachable.worst.binding_coil, 0);  // both coils tie: the first is named
  EXPECT_EQ(c.reachable.worst_axis, 0);
  EXPECT_EQ(c.max_relative_speed_mps, control::max_relative_speed_mps(c.plant, c.reachable_gradient_tpm));
  EXPECT_LT(c.max_relative_speed_mps, 5.34e-4);
  EXPECT_EQ(c.shaper.max_speed_mps, 5e-4);
}

TEST(ReachableGradientConfig, LowCurrentLimitsRefuseTheShippedAcceleration) {
  // 0.01 A reach 5e-5 T/m: a5 u = 8.2e-3 m/s^2 < 2e-2. The speed is lowered below that reach's
  // authority (about 5.3e-5 m/s) so that the acceleration is the first value refused.
  const std::string path =
      scenario_with("[coils]\ncurrent_limit_a = [0.01, 0.01]\n[limits]\nmax_speed_mps = 1e-5\n");
  const std::string e = error_of(path);
  std::remove(path.c_str());
  EXPECT_NE(e.find("limits.max_accel_mps2 = 0.02: out of range, allowed (0, 0.0082"), std::string::npos) << e;
  EXPECT_NE(e.find("]: the coils' current limits reach only 5e-05 T/m along axis 0 "
                   "(coil 0 at its 0.01 A limit; cap 0.01 T/m)"),
            std::string::npos)
      << e;
}

TEST(ReachableGradientConfig, TheCapStillSetsTheRangeWhereTheCoilsReachFurther) {
  // Shipped 5 A: the message is the cap's, as before, with no word of the current limits.
  const std::string path = scenario_with("[limits]\nmax_speed_mps = 0.05\n");
  const std::string e = error_of(path);
  std::remove(path.c_str());
  EXPECT_NE(e.find("limits.max_speed_mps = 0.05: out of range, allowed (0, 0.0100"), std::string::npos) << e;
  EXPECT_EQ(e.find("current limits"), std::string::npos) << e;
}

TEST(ReachableGradientConfig, ADiagonalTheCoilsReachLessFarThanEveryAxisSetsTheAuthority) {
  // Two axes, two coils, A = k [[1, 1], [1, -1]], k = 2.5e-3 T/m/A: A+ = A^-1 = (1 / 2k) [[1, 1], [1, -1]]
  // = 200 [[1, 1], [1, -1]] A per T/m. Along +-e0 or +-e1 each coil carries 200 A per T/m: at 2 A the
  // axes reach 2 / 200 = 0.01 T/m, the cap. Along the diagonal (1, 1) / sqrt 2 coil 0 carries
  // 200 sqrt 2 A per T/m: 2 / 282.84 = 7.0711e-3 T/m. The reference may point along it, so the authority
  // is the drag balance at 7.07e-3 T/m: 164 x 7.0711e-3 / 153.6 = 7.550e-3 m/s by Stokes drag alone,
  // the quadratic terms a little less; 9e-3 m/s is refused, where the cap alone would allow it.
  const std::string path = "/tmp/ema_reachable_diagonal_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_2d.toml\"\n"
                      << "[coils]\nactuation_tpm_per_a = [[2.5e-3, 2.5e-3], [2.5e-3, -2.5e-3]]\n"
                      << "current_limit_a = [2.0, 2.0]\n";
  const Scenario c = load_scenario(path);
  const double diagonal = 2.0 / (200.0 * std::sqrt(2.0));
  EXPECT_NEAR(c.reachable.axis[0].positive.gradient_tpm, 0.01, 1e-12);
  EXPECT_NEAR(c.reachable.axis[1].positive.gradient_tpm, 0.01, 1e-12);
  EXPECT_NEAR(c.reachable_gradient_tpm, diagonal, diagonal * 1e-9);
  EXPECT_LT(c.max_relative_speed_mps, 164.0 * diagonal / 153.6);
  std::ofstream(path, std::ios::app) << "[limits]\nmax_speed_mps = 9e-3\n";
  const std::string e = error_of(path);
  std::remove(path.c_str());
  EXPECT_NE(e.find("limits.max_speed_mps = 0.009: out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("the coils' current limits reach only 0.00707107 T/m in the worst direction, diagonals included"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace ema::firmware
