#include "firmware/system_check/check_line.hpp"

#include <cstdio>

namespace ema::firmware::system_check {

const char* outcome_word(Outcome o) {
  switch (o) {
    case Outcome::kPass: return "pass";
    case Outcome::kWarn: return "warn";
    case Outcome::kFail: return "fail";
  }
  return "?";
}

std::string format_line(const CheckLine& line) {
  char head[64];
  std::snprintf(head, sizeof head, "%s  %-20s ", outcome_word(line.outcome), line.name.c_str());
  std::string s = head + line.found + "; expected " + line.expected;
  if (line.outcome != Outcome::kPass && !line.fix.empty()) s += "; fix: " + line.fix;
  return s;
}

Tally tally(std::span<const CheckLine> lines) {
  Tally t;
  for (const CheckLine& l : lines) {
    if (l.outcome == Outcome::kPass) ++t.pass;
    else if (l.outcome == Outcome::kWarn) ++t.warn;
    else ++t.fail;
  }
  return t;
}

int exit_status(const Tally& t) {
  if (t.fail > 0) return kExitFailed;
  return t.warn > 0 ? kExitWarnings : kExitAllPass;
}

std::string format_tally(const Tally& t) {
  char buf[200];
  const char* meaning = t.fail > 0   ? "a check failed: energize nothing until it is fixed"
                        : t.warn > 0 ? "no check failed; read the warnings"
                                     : "every check passed";
  std::snprintf(buf, sizeof buf, "check-system: %d pass, %d warn, %d fail: %s (exit status %d)", t.pass, t.warn,
                t.fail, meaning, exit_status(t));
  return buf;
}

}  // namespace ema::firmware::system_check
