// Bad configuration: every error names the file, the key, the value and the allowed range; the
// executable exits non-zero and runs nothing (no log is written).
#include "firmware/sim/scenario.hpp"
#include "firmware/config/config_reader.hpp"
#include "tests/support/config_error.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

namespace ema::testing {
namespace {

namespace fs = std::filesystem;

/// The node, or a test failure naming what was missing (the edits below expect the shipped layout).
template <typename T>
T& must(T* p, const char* what) {
  if (!p) throw std::runtime_error(std::string("shipped scenario lacks ") + what);
  return *p;
}

struct Outcome {
  int exit_code = -1;
  std::string output;
  bool log_written = false;
};

class ConfigErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ema_config_errors_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A complete, valid scenario (the shipped feasible one, includes resolved), edited by `edit`.
  std::string write(const std::function<void(toml::table&)>& edit, const char* base = "feasible_eq29_1d.toml") {
    toml::table t = firmware::load_toml_with_includes(std::string(EMA_CONFIG_DIR) + "/" + base);
    edit(t);
    const fs::path p = dir_ / "scenario.toml";
    std::ofstream(p) << t << "\n";
    return p.string();
  }

  Outcome run_exe(const std::string& scenario) {
    Outcome o;
    const fs::path log = dir_ / "run.csv";
    const std::string cmd = std::string(EMA_CONTROLLER_EXE) + " --scenario '" + scenario + "' --log '" +
                            log.string() + "' 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[512];
    while (p && fgets(buf, sizeof buf, p)) o.output += buf;
    const int st = p ? pclose(p) : -1;
    o.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    o.log_written = fs::exists(log);
    return o;
  }

  fs::path dir_;
};

TEST_F(ConfigErrors, ValidScenarioRuns) {
  // The baseline the other tests edit must itself be valid, or they would prove nothing.
  const std::string path = write([](toml::table&) {});
  EXPECT_EQ(config_error(path), "");
}

TEST_F(ConfigErrors, MissingKeyIsNamed) {
  const std::string path = write([](toml::table& t) { t["tuning"].as_table()->erase("g1_s"); });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("scenario.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("missing required key tuning.g1_s"), std::string::npos) << e;
  const Outcome o = run_exe(path);
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find("tuning.g1_s"), std::string::npos) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, WrongTypeIsNamedWithValueAndExpectation) {
  const std::string path = write([](toml::table& t) { t["tuning"].as_table()->insert_or_assign("g1_s", "fast"); });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("scenario.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("tuning.g1_s = \"fast\": wrong type, expected a number in (0, 10]"), std::string::npos) << e;
  EXPECT_EQ(run_exe(path).exit_code, 3);
}

TEST_F(ConfigErrors, CapAboveTheHardLimitIsRefusedWithItsRange) {
  const std::string path =
      write([](toml::table& t) { t["limits"].as_table()->insert_or_assign("gradient_cap_tpm", 0.02); });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("limits.gradient_cap_tpm = 0.02: out of range, allowed (0, 0.01]"), std::string::npos) << e;
  const Outcome o = run_exe(path);
  EXPECT_EQ(o.exit_code, 3);
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, ReferenceSpeedBeyondTheAuthorityIsRefused) {
  // At the cap the robot cannot move faster than about 1.0 cm/s relative to the blood (docs/physics.md sec. 4).
  const std::string path = write([](toml::table& t) { t["limits"].as_table()->insert_or_assign("max_speed_mps", 0.05); });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("limits.max_speed_mps = 0.05: out of range, allowed (0, 0.0100"), std::string::npos) << e;
}

TEST_F(ConfigErrors, UnknownKeyIsRefused) {
  const std::string path = write([](toml::table& t) { t["tuning"].as_table()->insert_or_assign("g3_s", 1.0); });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("tuning.g3_s = 1"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_EQ(run_exe(path).exit_code, 3);
}

TEST_F(ConfigErrors, UnknownChoiceListsTheAllowedWords) {
  const std::string path = write([](toml::table& t) { t["estimator"].as_table()->insert_or_assign("kind", "oracle"); });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("estimator.kind = \"oracle\": not allowed, expected one of"), std::string::npos) << e;
}

TEST_F(ConfigErrors, JoystickDeflectionOutOfRangeIsNamedWithItsRow) {
  const std::string path = write([](toml::table& t) {
    auto& script = must(t["sim"]["joystick"]["script"].as_array(), "sim.joystick.script");
    auto& row = must(must(script.get(1), "script row 1").as_array(), "script row 1 array");
    row.replace(row.begin() + 2, 1.5);
  });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("sim.joystick.script [1] deflection 0 = 1.5: out of range, allowed [-1, 1]"), std::string::npos) << e;
}

TEST_F(ConfigErrors, TheCanHalWithoutAJoystickSectionIsRefused) {
  // On the board a missing [joystick] must not fall back to the scenario's script (coils armed by a file).
  const std::string path = write([](toml::table& t) { t.erase("joystick"); }, "hil_feasible_eq29_1d.toml");
  const std::string e = config_error(path);
  EXPECT_NE(e.find("joystick missing: hal.kind = \"can\" needs a [joystick] section"), std::string::npos) << e;
}

TEST_F(ConfigErrors, AnEvdevJoystickOnTheSimulatedHalIsRefused) {
  const std::string path = write([](toml::table& t) { t.insert_or_assign("joystick", toml::table{{"source", "evdev"}}); });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("joystick.source = \"evdev\": the simulated HAL runs in virtual time"), std::string::npos) << e;
}

TEST_F(ConfigErrors, AJoystickCalibrationWithMaxBelowMinIsNamedAtItsLine) {
  const fs::path p = dir_ / "stick.toml";
  std::ofstream(p) << "include = \"" << EMA_CONFIG_DIR << "/hil_feasible_eq29_1d.toml\"\n"
                   << "[joystick]\nsource = \"evdev\"\ndevice = \"/dev/input/event7\"\n"
                   << "[[joystick.axes]]\ncode = 0\nmin = 100\nmax = 50\n";
  const std::string e = config_error(p.string());
  // Line 8 of the file above is "max = 50".
  EXPECT_NE(e.find("stick.toml:8: joystick.axes[0].max = 50: allowed greater than joystick.axes[0].min = 100"),
            std::string::npos) << e;
}

TEST_F(ConfigErrors, AJoystickReopenPeriodBelow10MsIsNamedAtItsLine) {
  const fs::path p = dir_ / "stick.toml";
  std::ofstream(p) << "include = \"" << EMA_CONFIG_DIR << "/hil_feasible_eq29_1d.toml\"\n"
                   << "[joystick]\nsource = \"evdev\"\ndevice = \"/dev/input/event7\"\nreopen_period_s = 0.005\n";
  const std::string e = config_error(p.string());
  // Line 5 of the file above is "reopen_period_s = 0.005".
  EXPECT_NE(e.find("stick.toml:5: joystick.reopen_period_s = 0.005: allowed 0 (never: a loss is latched) or 0.01 to 60"),
            std::string::npos) << e;
}

TEST_F(ConfigErrors, AJoystickDeviceThatCannotBeOpenedStopsTheControllerBeforeTheBus) {
  // Valid configuration, absent device: ema-controller exits 1 naming it, before any CAN interface or log
  // is opened (so this needs no vcan).
  const fs::path dev = dir_ / "no-such-event-node";
  const std::string path = write(
      [&](toml::table& t) {
        t.insert_or_assign("joystick", toml::table{{"source", "evdev"}, {"device", dev.string()}});
        t["can"].as_table()->insert_or_assign("interface", "emacan9");
      },
      "hil_feasible_eq29_1d.toml");
  const Outcome o = run_exe(path);
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("cannot open joystick " + dev.string() + ": No such file or directory"), std::string::npos)
      << o.output;
  EXPECT_EQ(o.output.find("CAN link refused"), std::string::npos) << o.output;  // emacan9 was never opened
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, SingularActuationMatrixIsRefused) {
  const std::string path = write([](toml::table& t) {
    auto& m = must(t["coils"]["actuation_tpm_per_a"].as_array(), "coils.actuation_tpm_per_a");
    auto& row = must(must(m.get(0), "matrix row 0").as_array(), "matrix row 0 array");
    row.replace(row.begin(), 0.0);
    row.replace(row.begin() + 1, 0.0);
  });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("coils.actuation_tpm_per_a"), std::string::npos) << e;
  EXPECT_NE(e.find("rank"), std::string::npos) << e;
}

TEST_F(ConfigErrors, MissingFileIsNamed) {
  const std::string e = config_error((dir_ / "nope.toml").string());
  EXPECT_NE(e.find("nope.toml: file not found"), std::string::npos) << e;
  EXPECT_EQ(run_exe((dir_ / "nope.toml").string()).exit_code, 3);
}

TEST_F(ConfigErrors, SyntaxErrorNamesLineAndColumn) {
  const fs::path p = dir_ / "broken.toml";
  std::ofstream(p) << "[loop]\nrate_hz = = 1000\n";
  const std::string e = config_error(p.string());
  EXPECT_NE(e.find("broken.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("TOML syntax error"), std::string::npos) << e;
}

}  // namespace
}  // namespace ema::testing
