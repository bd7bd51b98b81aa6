// The [bench] section: read by the emulated bench from the scenario file the controller also runs.
#include "bench/bench_config.hpp"
#include "firmware/config/config_reader.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace ema::bench {
namespace {

const std::string kHil = std::string(EMA_CONFIG_DIR) + "/hil_feasible_eq29_1d.toml";

std::string hil_with(const std::string& text) {
  const std::string path = "/tmp/ema_bench_config_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << "include = \"" << kHil << "\"\n" << text;
  return path;
}

TEST(bench_Config, ShippedHilScenarioGivesEachCoilItsInductanceAndResistance) {
  const BenchScenario b = load_bench_scenario(kHil);
  // config/hil_feasible_eq29_1d.toml: 2 coils, L = 1 mH and R = 1 ohm each.
  ASSERT_EQ(b.bench.inductance_h.size(), 2U);
  ASSERT_EQ(b.bench.resistance_ohm.size(), 2U);
  EXPECT_EQ(b.bench.inductance_h[1], 1e-3);
  EXPECT_EQ(b.bench.resistance_ohm[1], 1.0);
}

TEST(bench_Config, ControllerLeavesTheBenchSectionAlone) {
  // The controller's reading of the same file accepts [bench] without looking into it.
  const std::string path = hil_with("[bench]\ntemperature_c = 200\n");
  EXPECT_NO_THROW(firmware::load_scenario(path));
  try {
    load_bench_scenario(path);
    ADD_FAILURE() << "bench.temperature_c = 200 was accepted";
  } catch (const firmware::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bench.temperature_c"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("200"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(bench_Config, CoilCountMustMatchTheActuationMatrix) {
  // [coils] has 2 columns, so 3 inductances are refused with the count allowed.
  const std::string path = hil_with("[bench]\ncoil_inductance_h = [1e-3, 1e-3, 1e-3]\n");
  try {
    load_bench_scenario(path);
    ADD_FAILURE() << "3 inductances for 2 coils were accepted";
  } catch (const firmware::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bench.coil_inductance_h has 3 entries, allowed 2..2"), std::string::npos)
        << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ema::bench
