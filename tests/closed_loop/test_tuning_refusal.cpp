// The paper's literal integral rule (Ki = 1/(g1 g2)) with g1 = g2 = 0.05 s, tau = 0.1 s is unstable:
// refused at load, and with the override the simulation oscillates.
#include "closed_loop/sim_fixture.hpp"

#include "firmware/config/config_reader.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace ema::testing {
namespace {

std::string paper_rule_file() {
  const auto dir = std::filesystem::temp_directory_path() / "ema_tuning_refusal";
  std::filesystem::create_directories(dir);
  const auto path = dir / "paper_rule.toml";
  std::ofstream(path) << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_1d.toml\"\n"
                      << "[tuning]\nintegral_rule = \"paper\"\n"
                      << "[estimator]\nkind = \"truth\"\nflow = \"known\"\n";
  return path.string();
}

TEST(TuningRefusal, PaperLiteralRuleIsRefusedAtLoadNamingTheNumbers) {
  try {
    firmware::load_scenario(paper_rule_file());
    FAIL() << "an unstable tuning was accepted";
  } catch (const firmware::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("paper_rule.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("unstable"), std::string::npos) << m;
    EXPECT_NE(m.find("tau1 (1 + Kc) = 0.2"), std::string::npos) << m;  // 0.1 * (1 + 1)
    EXPECT_NE(m.find("tau2 Ki = 1"), std::string::npos) << m;          // 0.0025 * 400
  }
}

TEST(TuningRefusal, WithTheOverrideTheSimulationOscillates) {
  firmware::ConfigOverrides o;
  o.allow_unstable = true;
  firmware::Scenario cfg = firmware::load_scenario(paper_rule_file(), o);
  cfg.sim.duration_s = 10.0;
  const SimRun bad = run(cfg);
  firmware::Scenario good_cfg = cfg;
  good_cfg.tuning.rule = control::IntegralRule::kImc;
  good_cfg.gains = control::derive_gains(good_cfg.tuning);
  const SimRun good = run(good_cfg);
  // Oscillation: the gradient swings between the caps again and again. Count sign changes of u among
  // saturated cycles; a stable loop tracking this smooth reference makes none.
  int swings = 0;
  double last = 0.0;
  for (const auto& s : bad.samples) {
    if (!s.record.saturated) continue;
    const double u = s.record.u_tpm[0];
    if (last * u < 0.0) ++swings;
    last = u;
  }
  RecordProperty("swings", swings);
  RecordProperty("rms_unstable_m", std::to_string(bad.summary.rms_error_m));
  RecordProperty("rms_imc_m", std::to_string(good.summary.rms_error_m));
  EXPECT_GT(swings, 10);  // more than ten reversals at the cap in 10 s
  EXPECT_GT(bad.summary.rms_error_m, 10.0 * good.summary.rms_error_m);
}

}  // namespace
}  // namespace ema::testing
