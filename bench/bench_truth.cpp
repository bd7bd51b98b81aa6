#include "bench/bench_truth.hpp"

#include "bench/truth_settings.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace ema::bench {
namespace {

namespace ts = settings::truth;
using firmware::Section;

std::vector<int> indices(Section& s, const firmware::Setting& k, int lo, int hi, const std::string& what) {
  if (!s.has(k)) return {};
  std::vector<int> out;
  const std::vector<double> v = s.numbers(k, 1, 16);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] != std::floor(v[i]) || v[i] < lo || v[i] > hi)
      s.fail(k, "[" + std::to_string(i) + "] = " + firmware::number_text(v[i]) + ": not " + what + ", allowed " +
                    std::to_string(lo) + ".." + std::to_string(hi));
    out.push_back(static_cast<int>(v[i]));
  }
  return out;
}

std::vector<int> node_list(Section& s, const firmware::Setting& k, const BenchScenario& cfg) {
  std::vector<int> out = indices(s, k, 1, 127, "a node ID");
  const auto& ids = cfg.can.link.node_ids;
  for (int id : out)
    if (std::find(ids.begin(), ids.end(), id) == ids.end())
      s.fail(k, "= " + std::to_string(id) + ": not a configured node ([can] node_ids)");
  return out;
}

std::vector<double> per_coil(Section& s, const firmware::Setting& k, int coils) {
  if (!s.has(k)) return {};
  const auto n = static_cast<std::size_t>(coils);
  return s.numbers(k, n, n);
}

control::ActuationMatrix read_matrix(Section& s, int axes, int coils) {
  const auto rows = s.rows(ts::actuation_tpm_per_a, static_cast<std::size_t>(axes), static_cast<std::size_t>(axes));
  control::ActuationMatrix a(axes, coils);
  for (int r = 0; r < axes; ++r) {
    if (rows[static_cast<std::size_t>(r)].size() != static_cast<std::size_t>(coils))
      s.fail(ts::actuation_tpm_per_a, "[" + std::to_string(r) + "] has " +
                                          std::to_string(rows[static_cast<std::size_t>(r)].size()) +
                                          " entries, expected one per coil (" + std::to_string(coils) + ")");
    for (int c = 0; c < coils; ++c) a(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  }
  return a;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

BenchTruth load_bench_truth(const std::string& path, const BenchScenario& cfg) {
  const toml::table root = firmware::load_toml_with_includes(path);
  Section file(root, path, std::make_shared<std::vector<firmware::SettingValue>>());
  Section s = file.table("truth");
  file.finish();
  const int coils = static_cast<int>(cfg.actuation.cols());
  const int axes = static_cast<int>(cfg.actuation.rows());
  BenchTruth t;
  if (s.has(ts::swapped_coils)) {
    for (const auto& pair : s.rows(ts::swapped_coils, 1, 8)) {
      const bool ok = pair.size() == 2 && std::all_of(pair.begin(), pair.end(), [&](double x) {
                        return x == std::floor(x) && x >= 0 && x < coils;
                      }) && pair[0] != pair[1];
      if (!ok) s.fail(ts::swapped_coils, "holds a pair that is not two different coil indices 0.." +
                                             std::to_string(coils - 1));
      t.swapped_coils.emplace_back(static_cast<int>(pair[0]), static_cast<int>(pair[1]));
    }
  }
  t.inverted_coils = indices(s, ts::inverted_coils, 0, coils - 1, "a coil index");
  t.dead_coils = indices(s, ts::dead_coils, 0, coils - 1, "a coil index");
  t.absent_nodes = node_list(s, ts::absent_nodes, cfg);
  t.duplicate_nodes = node_list(s, ts::duplicate_nodes, cfg);
  const double perturbation = s.number(ts::actuation_perturbation);
  const int seed = s.integer(ts::actuation_seed);
  if (s.has(ts::actuation_tpm_per_a)) {
    if (perturbation > 0) s.fail(ts::actuation_perturbation, "given with actuation_tpm_per_a: give one of them");
    t.actuation_tpm_per_a = read_matrix(s, axes, coils);
  } else if (perturbation > 0) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::normal_distribution<double> n01(0.0, 1.0);
    control::ActuationMatrix a = cfg.actuation;
    for (int r = 0; r < axes; ++r)
      for (int c = 0; c < coils; ++c) a(r, c) *= 1.0 + perturbation * n01(rng);
    t.actuation_tpm_per_a = a;
  }
  t.bandwidth_hz = per_coil(s, ts::bandwidth_hz, coils);
  t.temperature_rise_c_per_a2 = per_coil(s, ts::temperature_rise_c_per_a2, coils);
  t.thermal_time_constant_s = s.number(ts::thermal_time_constant_s);
  t.still_phantom = s.boolean(ts::still_phantom);
  s.finish();
  return t;
}

control::ActuationMatrix true_actuation(const BenchScenario& cfg) {
  if (cfg.truth.actuation_tpm_per_a) return *cfg.truth.actuation_tpm_per_a;
  return cfg.actuation * (1.0 + cfg.sim.actuation_error);
}

void apply_truth(const BenchTruth& t, NodeConfig& node) {
  for (NodeChannel& ch : node.channels) {
    const int coil = ch.coil_index;  // the configured coil, cabled to this channel
    ch.physical_coil = coil;
    for (const auto& [a, b] : t.swapped_coils) {
      if (coil == a) ch.coil_index = b;
      else if (coil == b) ch.coil_index = a;
    }
    if (contains(t.inverted_coils, coil)) ch.polarity = -1.0;
    if (contains(t.dead_coils, coil)) ch.dead = true;
    const auto k = static_cast<std::size_t>(coil);
    // A first-order current loop of bandwidth f has the time constant L/R = 1 / (2 pi f).
    if (k < t.bandwidth_hz.size()) ch.inductance_h = ch.resistance_ohm / (2.0 * std::numbers::pi * t.bandwidth_hz[k]);
    if (k < t.temperature_rise_c_per_a2.size()) ch.temperature_rise_c_per_a2 = t.temperature_rise_c_per_a2[k];
    ch.thermal_time_constant_s = t.thermal_time_constant_s;
  }
}

bool absent(const BenchTruth& t, int node_id) { return contains(t.absent_nodes, node_id); }
bool duplicated(const BenchTruth& t, int node_id) { return contains(t.duplicate_nodes, node_id); }

}  // namespace ema::bench
