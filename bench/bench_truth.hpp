// The bench as it really is, where it differs from the configuration it is commissioned against: a
// crossed channel map, inverted or dead channels, missing or duplicated nodes, a true actuation matrix,
// each channel's current-loop bandwidth and heating, and a still phantom for calibration. Read from a
// TOML file of its own (ema-bench-sim --bench-truth FILE, table [truth]), so that the configuration stays
// the one the controller and emactl read.
#pragma once

#include "bench/bench_config.hpp"
#include "bench/truth.hpp"
#include "bench/driver_node.hpp"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ema::bench {


/// Reads a truth file against the scenario it modifies (coil indices and node IDs are checked against
/// it). Throws firmware::ConfigError naming the file, the key, the value and what is allowed.
BenchTruth load_bench_truth(const std::string& path, const BenchScenario& cfg);

/// The true actuation matrix: the truth's, else the configured one times (1 + [sim] actuation_error).
control::ActuationMatrix true_actuation(const BenchScenario& cfg);

/// Applies the truth to the channels of one node built from the configuration (slots, polarity, dead
/// outputs, bandwidth, heating).
void apply_truth(const BenchTruth& truth, NodeConfig& node);

/// True when the truth leaves node_id off the bus.
bool absent(const BenchTruth& truth, int node_id);
/// True when a second node answers with node_id.
bool duplicated(const BenchTruth& truth, int node_id);

}  // namespace ema::bench
