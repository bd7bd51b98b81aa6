// Bad configuration: every error names the file, the key, the value and the allowed range; the
// executable exits non-zero and runs nothing (no log is written).
#include "firmware/sim/scenario.hpp"
#include "firmware/config/config_reader.hpp"
#include "tests/support/config_error.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <grp.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <vector>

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
  bool timed_out = false;
};

/// A child that has not finished after this long is killed (SIGALRM) and reported as timed out.
constexpr unsigned kTimeoutS = 20;
/// The exit status of a child that was to run as nobody and could not.
constexpr int kCannotDropRoot = 125;

struct Child {
  int exit_code = -1;  ///< -1 when killed by a signal
  std::string output;  ///< stdout and stderr
  bool timed_out = false;
};

/// Runs body (which must end in _exit or exec) in a forked child whose stdout and stderr are collected,
/// with an alarm that outlives exec, optionally as the user nobody.
Child in_child(const std::function<void()>& body, bool as_nobody) {
  Child c;
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::close(fds[0]);
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[1]);
    ::alarm(kTimeoutS);
    if (as_nobody && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0))
      _exit(kCannotDropRoot);
    body();
    _exit(127);
  }
  ::close(fds[1]);
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    c.output.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  c.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  c.timed_out = WIFSIGNALED(st) && WTERMSIG(st) == SIGALRM;
  return c;
}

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

  /// ema-controller --scenario scenario, in a child killed after kTimeoutS (so a regression that blocks
  /// fails instead of hanging the suite), optionally as the unprivileged user nobody. EMA_CONTROLLER_COMMAND
  /// (tests/CMakeLists.txt) is the executable's path, after the emulator's words in a cross build.
  Outcome run_exe(const std::string& scenario, bool as_nobody = false) {
    Outcome o;
    const fs::path log = dir_ / "run.csv";
    const std::string log_s = log.string();
    std::vector<const char*> argv = {EMA_CONTROLLER_COMMAND};
    argv.insert(argv.end(), {"--scenario", scenario.c_str(), "--log", log_s.c_str(), nullptr});
    const Child c = in_child(
        [&] {
          ::execv(argv[0], const_cast<char* const*>(argv.data()));
          _exit(127);
        },
        as_nobody);
    o.output = c.output;
    o.exit_code = c.exit_code;
    o.timed_out = c.timed_out;
    o.log_written = fs::exists(log);
    return o;
  }

  /// config_error(path), computed in a child as run_exe() runs the executable: bounded, optionally as nobody.
  Child config_error_in_child(const std::string& path, bool as_nobody = false) {
    return in_child(
        [&] {
          const std::string e = config_error(path);
          [[maybe_unused]] const ssize_t n = ::write(1, e.data(), e.size());
          _exit(0);
        },
        as_nobody);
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

TEST_F(ConfigErrors, TelemetryDestinationThatIsNotAnAddressIsNamed) {
  const std::string path = write([](toml::table& t) {
    t.insert_or_assign("telemetry", toml::table{{"destination", "monitor.local"}});
  });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("telemetry.destination = \"monitor.local\": not an IPv4 address"), std::string::npos) << e;
  EXPECT_EQ(run_exe(path).exit_code, 3);
}

TEST_F(ConfigErrors, TelemetryFasterThanTheLoopIsRefused) {
  // A sample is one cycle: the 1 kHz loop of the scenario gives at most 1000 samples per second.
  const std::string path = write([](toml::table& t) {
    t.insert_or_assign("telemetry", toml::table{{"rate_hz", 1500.0}});
  });
  const std::string e = config_error(path);
  EXPECT_NE(e.find("telemetry.rate_hz = 1500: out of range, allowed [1, 1000]"), std::string::npos) << e;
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

// Files that are not configuration files. Each refusal names the file and why, and the executable exits 3
// without writing a log. (A FIFO, directory, device, dangling link, oversized file, a file mode 000 read as
// an unprivileged user, and a regular file whose read fails are all made real here, also as root.)

TEST_F(ConfigErrors, AFifoIsRefusedInsteadOfWaitingForAWriter) {
  // Opening a FIFO for reading blocks until a writer comes; a regression here would hang, so both the
  // reader and the executable run in children that are killed after kTimeoutS.
  const fs::path p = dir_ / "pipe.toml";
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0) << std::strerror(errno);
  const Child c = config_error_in_child(p.string());
  ASSERT_FALSE(c.timed_out) << "reading a FIFO blocked";
  EXPECT_NE(c.output.find(p.string() + ": is a FIFO (named pipe), not a configuration file"), std::string::npos)
      << c.output;
  const Outcome o = run_exe(p.string());
  ASSERT_FALSE(o.timed_out) << "ema-controller --scenario on a FIFO blocked";
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find(p.string() + ": is a FIFO"), std::string::npos) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, ADirectoryIsRefusedAsADirectoryNotAsAFileWithoutKeys) {
  const fs::path p = dir_ / "conf.d";
  fs::create_directory(p);
  const std::string e = config_error(p.string());
  EXPECT_NE(e.find(p.string() + ": is a directory, not a configuration file"), std::string::npos) << e;
  const Outcome o = run_exe(p.string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find(p.string() + ": is a directory"), std::string::npos) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, ADeviceIsRefusedAsNotARegularFile) {
  // /dev/null reads as an empty file, which used to be reported as a file without a [loop] table.
  const std::string e = config_error("/dev/null");
  EXPECT_NE(e.find("/dev/null: is a character device, not a configuration file (only regular files are read)"),
            std::string::npos) << e;
  const Outcome o = run_exe("/dev/null");
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find("/dev/null: is a character device"), std::string::npos) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, ADanglingSymbolicLinkIsNamedWithItsTarget) {
  const fs::path p = dir_ / "current.toml";
  fs::create_symlink("gone.toml", p);
  const std::string e = config_error(p.string());
  EXPECT_NE(e.find(p.string() + ": file not found (a symbolic link to \"gone.toml\", which does not exist)"),
            std::string::npos) << e;
  const Outcome o = run_exe(p.string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find("a symbolic link to \"gone.toml\""), std::string::npos) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, AFileThatCannotBeOpenedIsRefusedWithTheSystemsReason) {
  // Mode 000 does not stop root, so as root the file is read by children that first become nobody.
  const std::string path = write([](toml::table&) {});
  fs::permissions(path, fs::perms::none);
  fs::permissions(dir_, fs::perms::others_exec | fs::perms::group_exec, fs::perm_options::add);
  const bool as_nobody = ::geteuid() == 0;
  const Child c = config_error_in_child(path, as_nobody);
  if (c.exit_code == kCannotDropRoot) GTEST_SKIP() << "cannot become nobody, and root reads a mode-000 file";
  EXPECT_EQ(c.output, path + ": cannot be opened: Permission denied");
  const Outcome o = run_exe(path, as_nobody);
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find(path + ": cannot be opened: Permission denied"), std::string::npos) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, AFileWhoseReadFailsIsRefusedWithTheSystemsReasonNotAsASyntaxError) {
  // /proc/self/mem is a regular file that opens, even for root, and whose read at offset 0 fails (EIO:
  // nothing is mapped there); it used to be reported as ":0:0: TOML syntax error".
  const int fd = ::open("/proc/self/mem", O_RDONLY);
  if (fd < 0) GTEST_SKIP() << "no /proc/self/mem to open";
  char b;
  const bool read_fails = ::read(fd, &b, 1) < 0;
  ::close(fd);
  if (!read_fails) GTEST_SKIP() << "/proc/self/mem reads at offset 0 here";
  const std::string e = config_error("/proc/self/mem");
  EXPECT_EQ(e, "/proc/self/mem: cannot be read: Input/output error");
  const Outcome o = run_exe("/proc/self/mem");
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find("/proc/self/mem: cannot be read: Input/output error"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("syntax error"), std::string::npos) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, AFileOverTheSizeLimitIsRefusedFromItsSizeBeforeItIsRead) {
  // An array of zeros one byte over the limit: refused from stat(), so it neither takes the parser's time
  // nor its memory.
  const fs::path p = dir_ / "huge.toml";
  const std::size_t size = firmware::kConfigFileMaxBytes + 1;
  {
    std::string text = "samples = [0";
    while (text.size() + 4 < size) text += ", 0";
    text += "]";
    text.append(size - 1 - text.size(), ' ');
    text += "\n";
    ASSERT_EQ(text.size(), size);
    std::ofstream(p) << text;
  }
  const std::string e = config_error(p.string());
  EXPECT_EQ(e, p.string() + ": is 1048577 bytes, larger than the 1048576-byte (1 MiB) limit on a configuration file");
  const Outcome o = run_exe(p.string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find("is 1048577 bytes, larger than the 1048576-byte (1 MiB) limit"), std::string::npos)
      << o.output;
  EXPECT_FALSE(o.log_written);
}

// Includes: an error in reaching the included file names the including file, the line of the include and
// the path it resolved to.

TEST_F(ConfigErrors, AMissingIncludeNamesTheIncludingFileItsLineAndTheResolvedPath) {
  const fs::path p = dir_ / "scenario.toml";
  std::ofstream(p) << "# a scenario on a base that is not there\n\ninclude = \"lib/base.toml\"\n";
  const std::string e = config_error(p.string());
  EXPECT_EQ(e, p.string() + ":3: include = \"lib/base.toml\": " + (dir_ / "lib/base.toml").string() +
                   ": file not found");
  const Outcome o = run_exe(p.string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find(p.string() + ":3: include = \"lib/base.toml\": "), std::string::npos) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, AnIncludeThatIsADirectoryNamesTheIncludeAndTheReason) {
  fs::create_directory(dir_ / "base.toml");
  const fs::path p = dir_ / "top.toml";
  std::ofstream(p) << "include = \"base.toml\"\n";
  const std::string e = config_error(p.string());
  EXPECT_EQ(e, p.string() + ":1: include = \"base.toml\": " + (dir_ / "base.toml").string() +
                   ": is a directory, not a configuration file (only regular files are read)");
  const Outcome o = run_exe(p.string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, AnIncludeThatIsNotAStringNamesItsLine) {
  const fs::path p = dir_ / "top.toml";
  std::ofstream(p) << "# base by number?\ninclude = 42\n";
  const std::string e = config_error(p.string());
  EXPECT_EQ(e, p.string() + ":2: include = 42: wrong type, expected a file name string (relative to this file)");
  const Outcome o = run_exe(p.string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, AnIncludeIsResolvedRelativeToTheIncludingFile) {
  // Not to the working directory: the tests run from the build tree, the files are in dir_.
  const std::string full = write([](toml::table&) {});
  fs::create_directories(dir_ / "lib");
  fs::rename(full, dir_ / "lib" / "base.toml");
  const fs::path p = dir_ / "top.toml";
  std::ofstream(p) << "include = \"lib/base.toml\"\n";
  EXPECT_EQ(config_error(p.string()), "");
}

TEST_F(ConfigErrors, AnIncludeLoopIsRefused) {
  std::ofstream(dir_ / "a.toml") << "include = \"b.toml\"\n";
  std::ofstream(dir_ / "b.toml") << "include = \"a.toml\"\n";
  const std::string e = config_error((dir_ / "a.toml").string());
  // a -> b -> a ... : the ninth include, of b by a, is the one refused.
  EXPECT_EQ(e, (dir_ / "a.toml").string() + ":1: include = \"b.toml\": " + (dir_ / "b.toml").string() +
                   ": include chain deeper than 8 files (an include loop?)");
  const Outcome o = run_exe((dir_ / "a.toml").string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_FALSE(o.log_written);
}

TEST_F(ConfigErrors, AnEmptyWorkspaceNamesBothValuesAndTheAxis) {
  const fs::path p = dir_ / "box.toml";
  std::ofstream(p) << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_1d.toml\"\n"
                   << "[supervisor]\nworkspace_min_m = [0.01]\nworkspace_max_m = [0.01]\n";
  const std::string e = config_error(p.string());
  // Line 4 of the file above is "workspace_max_m = [0.01]".
  EXPECT_EQ(e, p.string() + ":4: supervisor.workspace_max_m [0] = 0.01: allowed greater than "
                            "supervisor.workspace_min_m [0] = 0.01 (axis 0; the workspace box would be empty)");
  const Outcome o = run_exe(p.string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_FALSE(o.log_written);
}

}  // namespace
}  // namespace ema::testing
