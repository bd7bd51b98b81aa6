// One line of the board's pre-flight (ema-controller --check-system): what a check found, what the
// configuration expects, and the fix, with one of three outcomes.
#pragma once

#include <span>
#include <string>

namespace ema::firmware::system_check {

/// pass: as the configuration needs it. warn: the controller runs as configured, but something a bench
/// engineer should know or fix (a stock kernel, a virtual bus, a governor). fail: the controller would not
/// run as configured (a refused privilege, a missing or bus-off interface, a wrong bit rate, a busy port):
/// energize nothing until it is fixed.
enum class Outcome { kPass, kWarn, kFail };

struct CheckLine {
  Outcome outcome = Outcome::kPass;
  std::string name;      ///< what is checked ("kernel", "can bit rate")
  std::string found;     ///< what the system has
  std::string expected;  ///< what the configuration needs, naming its key where one decides it
  std::string fix;       ///< the command or setting that fixes it; empty on a pass
};

/// Exit statuses of --check-system (the configuration's own errors keep the controller's 2 and 3).
inline constexpr int kExitAllPass = 0;
inline constexpr int kExitWarnings = 9;   ///< at least one warning, no failure
inline constexpr int kExitFailed = 10;    ///< at least one failure

/// "pass", "warn", "fail".
const char* outcome_word(Outcome o);

/// "warn  kernel            FOUND; expected EXPECTED; fix: FIX" (no fix on a pass).
std::string format_line(const CheckLine& line);

struct Tally {
  int pass = 0;
  int warn = 0;
  int fail = 0;
};

Tally tally(std::span<const CheckLine> lines);

/// kExitFailed with any failure, else kExitWarnings with any warning, else kExitAllPass.
int exit_status(const Tally& t);

/// The closing line: the counts and what the exit status means.
std::string format_tally(const Tally& t);

}  // namespace ema::firmware::system_check
