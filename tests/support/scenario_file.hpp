// A scenario file for tests of the configuration's keys: a shipped scenario plus lines of one table,
// written where the test may write.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace ema::testing {

/// Path of a scenario that includes config_dir/base_name and adds [table] with lines; the file is named
/// after the process and the running test, so tests side by side do not share it. The caller removes it.
inline std::string scenario_with(const std::string& config_dir, const std::string& base_name, const std::string& table,
                                 const std::string& lines) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("ema_" + table + "_" + std::to_string(::getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".toml");
  std::ofstream(p) << "include = \"" << config_dir << "/" << base_name << "\"\n[" << table << "]\n" << lines;
  return p.string();
}

}  // namespace ema::testing
