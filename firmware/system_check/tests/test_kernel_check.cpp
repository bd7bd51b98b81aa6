#include "firmware/system_check/clock_check.hpp"
#include "firmware/system_check/kernel_check.hpp"
#include "root_folder.hpp"

#include <gtest/gtest.h>

namespace ema::firmware::system_check {
namespace {

TEST(PreemptRt, RealtimeFileReadingOnePasses) {
  testing::RootFolder root;
  root.write("/sys/kernel/realtime", "1\n");
  EXPECT_EQ(check_preempt_rt(root.path(), "#1 SMP PREEMPT_DYNAMIC").outcome, Outcome::kPass);
}

TEST(PreemptRt, VersionStringNamingPreemptRtPasses) {
  testing::RootFolder root;  // an older RT kernel without the file
  EXPECT_EQ(check_preempt_rt(root.path(), "#1 SMP PREEMPT_RT Debian 6.1.0-rt").outcome, Outcome::kPass);
}

TEST(PreemptRt, StockKernelWarnsAndNamesWhatItFound) {
  testing::RootFolder root;
  const CheckLine l = check_preempt_rt(root.path(), "#1 SMP PREEMPT_DYNAMIC");
  EXPECT_EQ(l.outcome, Outcome::kWarn);
  EXPECT_NE(l.found.find("no /sys/kernel/realtime"), std::string::npos) << l.found;
  EXPECT_NE(l.found.find("PREEMPT_DYNAMIC"), std::string::npos) << l.found;
  EXPECT_NE(l.fix.find("linux-image-rt"), std::string::npos);
}

TEST(PreemptRt, RealtimeFileReadingZeroWarns) {
  testing::RootFolder root;
  root.write("/sys/kernel/realtime", "0\n");
  EXPECT_EQ(check_preempt_rt(root.path(), "#1 SMP").outcome, Outcome::kWarn);
}

TEST(ClockSync, UnsynchronisedFailsOnlyWhenRequired) {
  const ClockState unsync{false, 16000000, 16000000};
  EXPECT_EQ(check_clock_sync(unsync, true).outcome, Outcome::kFail);
  const CheckLine not_required = check_clock_sync(unsync, false);
  EXPECT_EQ(not_required.outcome, Outcome::kPass);
  EXPECT_NE(not_required.found.find("unsynchronised"), std::string::npos);  // still says what it is
}

TEST(ClockSync, SynchronisedPassesWhenRequired) {
  const CheckLine l = check_clock_sync(ClockState{true, 1200, 30}, true);
  EXPECT_EQ(l.outcome, Outcome::kPass);
  EXPECT_NE(l.found.find("max error 1200 us"), std::string::npos) << l.found;
}

}  // namespace
}  // namespace ema::firmware::system_check
