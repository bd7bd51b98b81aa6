// How the emulated bench differs from its configuration (read by bench/bench_truth.hpp).
#pragma once

#include "control/types.hpp"

#include <optional>
#include <utility>
#include <vector>

namespace ema::bench {

/// The bench as it really is. The default is a bench exactly as configured.
struct BenchTruth {
  std::vector<std::pair<int, int>> swapped_coils;  ///< channels of coils a and b follow each other's slot
  std::vector<int> inverted_coils;                 ///< drive and measure -setpoint
  std::vector<int> dead_coils;                     ///< stay at 0 A
  std::vector<int> absent_nodes;                   ///< configured, not on the bus
  std::vector<int> duplicate_nodes;                ///< a second node answers with this ID
  std::optional<control::ActuationMatrix> actuation_tpm_per_a;  ///< [T/m/A] true matrix, if not configured
  std::vector<double> bandwidth_hz;                ///< [Hz] per coil; empty: [bench] L and R
  std::vector<double> temperature_rise_c_per_a2;   ///< [degC/A^2] per coil; empty: no heating
  double thermal_time_constant_s = 2.0;            ///< [s]
  bool still_phantom = false;                      ///< no flow
};

}  // namespace ema::bench
