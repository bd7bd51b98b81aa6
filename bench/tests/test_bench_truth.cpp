// A bench truth file: how its keys are read and refused, and what each fault does to an emulated node.
#include "bench/bench_truth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

namespace {

using namespace ema::drivers::can;
using ema::bench::BenchScenario;
using ema::bench::DriverNode;
using ema::bench::NodeConfig;

const std::string kCfg = std::string(EMA_CONFIG_DIR) + "/hil_commissioning_3d.toml";

std::string write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string refusal(const std::string& text, const BenchScenario& cfg) {
  try {
    ema::bench::load_bench_truth(write("truth.toml", text), cfg);
  } catch (const ema::firmware::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(bench_Truth, KeysAreReadAndCheckedAgainstTheScenario) {
  const BenchScenario cfg = ema::bench::load_bench_scenario(kCfg);
  const auto t = ema::bench::load_bench_truth(
      write("ok.toml", "[truth]\nswapped_coils = [[0, 1]]\ninverted_coils = [3]\ndead_coils = [5]\n"
                       "absent_nodes = [4]\nduplicate_nodes = [2]\nstill_phantom = true\n"),
      cfg);
  ASSERT_EQ(t.swapped_coils.size(), 1U);
  EXPECT_EQ(t.swapped_coils[0], std::make_pair(0, 1));
  EXPECT_TRUE(ema::bench::absent(t, 4));
  EXPECT_TRUE(ema::bench::duplicated(t, 2));
  EXPECT_TRUE(t.still_phantom);
  EXPECT_NE(refusal("[truth]\ninverted_coils = [8]\n", cfg).find("truth.inverted_coils [0] = 8: not a coil index, allowed 0..7"),
            std::string::npos);
  EXPECT_NE(refusal("[truth]\nabsent_nodes = [9]\n", cfg).find("9: not a configured node"), std::string::npos);
  EXPECT_NE(refusal("[truth]\nswaped_coils = [[0, 1]]\n", cfg).find("unknown key"), std::string::npos);
  EXPECT_NE(refusal("[truth]\nactuation_tpm_per_a = [[1, 2]]\n", cfg).find("rows"), std::string::npos);
}

TEST(bench_Truth, SeededPerturbationIsReproducibleAndOnlyPerturbs) {
  const BenchScenario cfg = ema::bench::load_bench_scenario(kCfg);
  const std::string text = "[truth]\nactuation_perturbation = 0.1\nactuation_seed = 7\n";
  const auto a = ema::bench::load_bench_truth(write("p.toml", text), cfg);
  const auto b = ema::bench::load_bench_truth(write("p.toml", text), cfg);
  ASSERT_TRUE(a.actuation_tpm_per_a);
  EXPECT_EQ(*a.actuation_tpm_per_a, *b.actuation_tpm_per_a);
  // Entry by entry (1 + 0.1 N(0, 1)) times the configured one: same signs beyond 10 sigma are certain.
  EXPECT_FALSE(a.actuation_tpm_per_a->isApprox(cfg.actuation));
  EXPECT_TRUE((a.actuation_tpm_per_a->array() * cfg.actuation.array() > 0).all());
}

// Node 1 with coils 0 and 1 on channels 0 and 1, L = 1 mH, R = 1 ohm.
NodeConfig node() {
  NodeConfig c;
  c.node_id = 1;
  c.channels = {{0, 0, 1e-3, 1.0, 5.0}, {1, 1, 1e-3, 1.0, 5.0}};
  return c;
}

/// Currents of both channels after 50 cycles of 1 ms (50 tau) of setpoints i0, i1.
std::pair<double, double> settled(const NodeConfig& c, double i0, double i1) {
  DriverNode n(c);
  n.power_on(0);
  n.on_frame(encode(Nmt{NmtCommand::kStart, 0}), 0);
  SetpointGroup g;
  g.group = 1;
  g.current_counts[0] = current_to_counts(i0, 0.01);
  g.current_counts[1] = current_to_counts(i1, 0.01);
  for (int ms = 1; ms <= 50; ++ms) {
    const std::int64_t t = ms * 1'000'000LL;
    n.on_frame(encode(g), t);
    n.on_frame(encode(Sync{g.counter}), t);
    g.counter = e2e_next_counter(g.counter);
    n.tick(t);
  }
  return {n.current_a(0), n.current_a(1)};
}

TEST(bench_Truth, SwapInversionAndDeadChannelActOnTheNode) {
  ema::bench::BenchTruth t;
  t.swapped_coils = {{0, 1}};
  NodeConfig swapped = node();
  ema::bench::apply_truth(t, swapped);
  auto [a, b] = settled(swapped, 0.3, 0.0);
  EXPECT_NEAR(a, 0.0, 1e-9);  // channel 0 follows coil 1's slot
  EXPECT_NEAR(b, 0.3, 1e-6);  // channel 1 follows coil 0's
  EXPECT_EQ(swapped.channels[0].physical_coil, 0);  // and stays cabled to coil 0
  t = {};
  t.inverted_coils = {0};
  t.dead_coils = {1};
  NodeConfig faulty = node();
  ema::bench::apply_truth(t, faulty);
  std::tie(a, b) = settled(faulty, 0.3, 0.3);
  EXPECT_NEAR(a, -0.3, 1e-6);
  EXPECT_NEAR(b, 0.0, 1e-9);
}

TEST(bench_Truth, BandwidthSetsTheCurrentLoopsTimeConstant) {
  // f = 5 Hz: L/R = 1 / (2 pi 5) = 31.8 ms; with R = 1 ohm, L = 31.8 mH.
  ema::bench::BenchTruth t;
  t.bandwidth_hz = {5.0, 5.0};
  NodeConfig c = node();
  ema::bench::apply_truth(t, c);
  EXPECT_NEAR(c.channels[0].inductance_h, 1.0 / (2 * std::numbers::pi * 5.0), 1e-12);
}

}  // namespace
