// Every shipped scenario: the cap holds at every cycle, and the paper-flow ones report lost authority.
#include "closed_loop/sim_fixture.hpp"

#include "control/gradient_cap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace ema::testing {
namespace {

std::vector<std::string> shipped_scenarios() {
  // Scenario files are the ones that are not shared bases (base.toml, axes_*.toml).
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(EMA_CONFIG_DIR)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".toml" || name == "base.toml" || name.rfind("axes_", 0) == 0) continue;
    out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Scenarios, ThereAreSeedAndFeasibleScenariosIn1dAnd2d) {
  const auto all = shipped_scenarios();
  auto has = [&](const std::string& n) { return std::find(all.begin(), all.end(), n) != all.end(); };
  EXPECT_TRUE(has("seed_constant_flow_1d.toml"));
  EXPECT_TRUE(has("seed_eq30_1d.toml"));
  EXPECT_TRUE(has("seed_eq29_1d.toml"));
  EXPECT_TRUE(has("feasible_eq29_1d.toml"));
  EXPECT_TRUE(has("feasible_eq29_2d.toml"));
}

// One test per shipped scenario, so that each has its own time limit and ctest runs them side by side.
class EveryScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryScenario, AppliedGradientNeverExceedsTheCapAtAnyCycle) {
  const std::string& name = GetParam();
  firmware::Scenario cfg = shipped(name);
  // A bench scenario's duration is a ceiling for runs the operator stops (hil_commissioning_3d: 600 s):
  // the first kCheckedS of it are checked, which covers its start, arming and tracking; the simulated
  // scenarios (20 s) run whole.
  constexpr double kCheckedS = 60.0;
  cfg.sim.duration_s = std::min(cfg.sim.duration_s, kCheckedS);
  std::uint64_t cycles = 0;
  double worst = 0.0;
  firmware::run_simulation(cfg, [&](const firmware::LogRow& s) {
    ++cycles;
    worst = std::max(worst, s.record.u_tpm.norm());
  });
  EXPECT_GT(cycles, 0u) << name;
  // The applied gradient is A i after the cap and current scaling; rounding in A A+ allows 1e-12.
  EXPECT_LE(worst, cfg.gradient_cap_tpm * (1 + 1e-12)) << name;
  EXPECT_LE(cfg.gradient_cap_tpm, control::kGradientCapLimitTpm) << name;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(0, info.param.size() - std::string(".toml").size());
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Shipped, EveryScenario, ::testing::ValuesIn(shipped_scenarios()), test_name);

TEST(Scenarios, PaperFlowScenariosReportLostAuthorityAndNeverClaimTracking) {
  int seen = 0;
  for (const std::string& name : shipped_scenarios()) {
    if (name.rfind("seed_", 0) != 0) continue;
    ++seen;
    const firmware::RunSummary s = firmware::run_simulation(shipped(name));
    // Holding against these flows needs at least 0.038 T/m, beyond the 1e-2 T/m cap (docs/physics.md
    // section 4): the figures say authority lost; a fault on the way (eq. 30's step) wins the verdict.
    EXPECT_TRUE(s.authority_lost) << name;
    EXPECT_EQ(s.verdict, s.fault_flags == 0 ? firmware::Verdict::kAuthorityLost : firmware::Verdict::kFaulted)
        << name << ": " << firmware::to_string(s.verdict) << ": " << s.reason;
  }
  EXPECT_EQ(seen, 3);
}

TEST(Scenarios, FeasibleScenariosReportFeasible) {
  for (const std::string& name : shipped_scenarios()) {
    if (name.rfind("feasible_", 0) != 0) continue;
    const firmware::RunSummary s = firmware::run_simulation(shipped(name));
    EXPECT_FALSE(s.authority_lost) << name << ": " << s.reason;
    EXPECT_EQ(s.fault_flags, 0u) << name;
    EXPECT_EQ(s.verdict, firmware::Verdict::kTracked) << name << ": " << s.reason;
  }
}

}  // namespace
}  // namespace ema::testing
