// The settings tables: every value a reader reads is declared in one of them, once, and every default
// lies inside its own allowed range.
#include "bench/bench_config.hpp"
#include "bench/bench_settings.hpp"
#include "firmware/config/settings.hpp"
#include "firmware/sim/scenario.hpp"
#include "firmware/sim/sim_settings.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace ema::firmware {
namespace {

std::vector<const Setting*> all_settings() {
  std::vector<const Setting*> all;
  for (const Setting* s : settings::kBoardSettings) all.push_back(s);
  for (const Setting* s : settings::kSimSettings) all.push_back(s);
  for (const Setting* s : bench::settings::kBenchSettings) all.push_back(s);
  return all;
}

TEST(SettingsTable, EveryKeyIsDeclaredOnce) {
  std::set<std::string> paths;
  for (const Setting* s : all_settings()) EXPECT_TRUE(paths.insert(s->path()).second) << s->path() << " twice";
}

TEST(SettingsTable, EveryDefaultLiesInItsOwnRange) {
  for (const Setting* s : all_settings()) {
    if (std::isnan(s->fallback) || s->kind == SettingKind::kBoolean) continue;
    EXPECT_TRUE(s->range.contains(s->fallback) || (std::isinf(s->fallback) && s->range.hi == s->fallback))
        << s->path() << " default " << s->fallback << " outside " << s->range.text();
  }
}

TEST(SettingsTable, EveryChoiceHasItsDefaultAmongItsWords) {
  for (const Setting* s : all_settings()) {
    if (s->kind != SettingKind::kChoice || !s->default_note) continue;
    const std::string word = std::string(s->default_note).substr(1, std::string(s->default_note).size() - 2);
    EXPECT_NE(("|" + std::string(s->choices) + "|").find("|" + word + "|"), std::string::npos) << s->path();
  }
}

TEST(SettingsTable, EveryValueReadFromTheShippedFilesIsOneOfTheTables) {
  const std::vector<const Setting*> all = all_settings();
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(EMA_CONFIG_DIR)) {
    if (e.path().extension() != ".toml") continue;
    const std::string path = e.path().string();
    // Partial files (axes_*.toml, base.toml) are included by scenarios, not run alone.
    Scenario sc;
    try {
      sc = load_scenario(path);
    } catch (const ConfigError&) {
      continue;
    }
    std::vector<SettingValue> values = sc.values;
    if (sc.can.present && sc.has_sim) values = bench::load_bench_scenario(path).values;
    ++files;
    ASSERT_FALSE(values.empty()) << path;
    for (const SettingValue& v : values)
      EXPECT_NE(std::find(all.begin(), all.end(), v.setting), all.end()) << path << ": " << v.path;
  }
  EXPECT_GE(files, 8);  // the 8 shipped scenarios of config/
}

}  // namespace
}  // namespace ema::firmware
