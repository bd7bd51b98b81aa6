// The emulated bench's own configuration: the [bench] section (the coils' and drivers' hardware), read
// with the scenario it emulates ([sim], [coils], [can]) from the one file the controller also runs.
#pragma once

#include "bench/truth.hpp"
#include "firmware/sim/scenario.hpp"

#include <string>
#include <vector>

namespace ema::bench {

/// The physics of each emulated coil and driver ([bench]).
struct BenchCoilConfig {
  std::vector<double> inductance_h;    ///< [H] per coil (default 1 mH)
  std::vector<double> resistance_ohm;  ///< [ohm] per coil (default 1 ohm); L/R is the current loop's time constant
  double temperature_c = 35.0;         ///< [degC] output stage temperature reported in status
  double supply_v = 48.0;              ///< [V] supply voltage reported in status
};

/// A scenario with the bench's hardware.
struct BenchScenario : firmware::Scenario {
  BenchCoilConfig bench;
  BenchTruth truth;  ///< how the bench differs from the configuration (--bench-truth FILE)
};

/// Reads path as ema-bench-sim needs it: the scenario, [bench], and a [can] and a [sim] section.
/// Throws firmware::ConfigError naming file, key, value and range.
BenchScenario load_bench_scenario(const std::string& path);

}  // namespace ema::bench
