#include "firmware/system_check/check_line.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace ema::firmware::system_check {
namespace {

std::vector<CheckLine> with(std::vector<Outcome> outcomes) {
  std::vector<CheckLine> lines;
  for (Outcome o : outcomes) lines.push_back(CheckLine{o, "x", "found", "expected", "fix"});
  return lines;
}

TEST(ExitStatus, AnyFailureWinsThenAnyWarning) {
  EXPECT_EQ(exit_status(tally(with({Outcome::kPass, Outcome::kPass}))), kExitAllPass);
  EXPECT_EQ(exit_status(tally(with({Outcome::kPass, Outcome::kWarn}))), kExitWarnings);
  EXPECT_EQ(exit_status(tally(with({Outcome::kWarn, Outcome::kFail, Outcome::kPass}))), kExitFailed);
}

TEST(FormatLine, PassLeavesTheFixOut) {
  EXPECT_EQ(format_line(CheckLine{Outcome::kPass, "kernel", "PREEMPT_RT", "PREEMPT_RT", "unused"}),
            "pass  kernel               PREEMPT_RT; expected PREEMPT_RT");
  EXPECT_EQ(format_line(CheckLine{Outcome::kFail, "kernel", "a", "b", "c"}),
            "fail  kernel               a; expected b; fix: c");
}

}  // namespace
}  // namespace ema::firmware::system_check
