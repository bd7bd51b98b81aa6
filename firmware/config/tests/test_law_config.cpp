// [control] law = "glc" | "pid": the selection reaches the loop, and anything else is refused by name.
#include "firmware/sim/scenario.hpp"
#include "firmware/config/config_reader.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace ema::firmware {
namespace {

std::string scenario_with(const std::string& control_section) {
  const std::string path = "/tmp/ema_law_config_" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_1d.toml\"\n" << control_section;
  return path;
}

TEST(LawConfig, GlcWhenTheSectionIsAbsent) {
  const Scenario c = load_scenario(std::string(EMA_CONFIG_DIR) + "/feasible_eq29_1d.toml");
  EXPECT_EQ(c.law.law, control::ControlLawKind::kGlc);
  EXPECT_GT(c.law.pid.kp_tpm_per_m, 0.0);  // derived anyway, for a comparison to switch to
}

TEST(LawConfig, PidIsSelectable) {
  const std::string path = scenario_with("[control]\nlaw = \"pid\"\n");
  const Scenario c = load_scenario(path);
  std::remove(path.c_str());
  EXPECT_EQ(c.law.law, control::ControlLawKind::kPid);
}

TEST(LawConfig, UnknownLawIsRefusedNamingTheKey) {
  const std::string path = scenario_with("[control]\nlaw = \"lqr\"\n");
  try {
    load_scenario(path);
    ADD_FAILURE() << "law = \"lqr\" was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("law"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lqr"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ema::firmware
