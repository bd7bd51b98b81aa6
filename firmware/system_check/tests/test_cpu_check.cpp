#include "firmware/system_check/cpu_check.hpp"
#include "root_folder.hpp"

#include <gtest/gtest.h>

namespace ema::firmware::system_check {
namespace {

// A 4-CPU board with CPU 3 isolated (isolcpus=3).
void four_cpus_one_isolated(const testing::RootFolder& root) {
  root.write("/sys/devices/system/cpu/online", "0-3\n");
  root.write("/sys/devices/system/cpu/isolated", "3\n");
}

RuntimeConfig pinned(int cpu) {
  RuntimeConfig r;
  r.cpu = cpu;
  return r;
}

TEST(CpuIsolation, PinnedToTheIsolatedCpuPasses) {
  testing::RootFolder root;
  four_cpus_one_isolated(root);
  EXPECT_EQ(check_cpu_isolation(root.path(), pinned(3), {0, 1, 2, 3}).outcome, Outcome::kPass);
}

TEST(CpuIsolation, PinnedToASharedCpuWarnsWithTheKernelCommandLine) {
  testing::RootFolder root;
  four_cpus_one_isolated(root);
  const CheckLine l = check_cpu_isolation(root.path(), pinned(2), {0, 1, 2, 3});
  EXPECT_EQ(l.outcome, Outcome::kWarn);
  EXPECT_EQ(l.fix, "isolcpus=2 nohz_full=2 rcu_nocbs=2 on the kernel command line");
}

TEST(CpuIsolation, OfflineOrDisallowedCpuFails) {
  testing::RootFolder root;
  four_cpus_one_isolated(root);
  EXPECT_EQ(check_cpu_isolation(root.path(), pinned(5), {}).outcome, Outcome::kFail);         // not online
  EXPECT_EQ(check_cpu_isolation(root.path(), pinned(3), {0, 1}).outcome, Outcome::kFail);     // outside the set
}

TEST(CpuIsolation, UnpinnedWithIsolatedCpusWarnsNamingOne) {
  testing::RootFolder root;
  four_cpus_one_isolated(root);
  const CheckLine l = check_cpu_isolation(root.path(), pinned(-1), {});
  EXPECT_EQ(l.outcome, Outcome::kWarn);
  EXPECT_EQ(l.fix, "runtime.cpu = 3");
}

TEST(CpuIsolation, UnpinnedWithoutIsolatedCpusPasses) {
  testing::RootFolder root;
  root.write("/sys/devices/system/cpu/online", "0-1\n");
  root.write("/sys/devices/system/cpu/isolated", "\n");
  EXPECT_EQ(check_cpu_isolation(root.path(), pinned(-1), {}).outcome, Outcome::kPass);
}

TEST(LoopCpus, PinnedIsThatCpuUnpinnedIsEveryAllowedOrOnlineCpu) {
  testing::RootFolder root;
  four_cpus_one_isolated(root);
  EXPECT_EQ(loop_cpus(root.path(), pinned(2), {0, 1}), std::vector<int>{2});
  EXPECT_EQ(loop_cpus(root.path(), pinned(-1), {0, 1}), (std::vector<int>{0, 1}));
  EXPECT_EQ(loop_cpus(root.path(), pinned(-1), {}), (std::vector<int>{0, 1, 2, 3}));
}

TEST(Governor, PerformancePassesOthersWarnNamingTheCpu) {
  testing::RootFolder root;
  root.write("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor", "performance\n");
  root.write("/sys/devices/system/cpu/cpu1/cpufreq/scaling_governor", "schedutil\n");
  EXPECT_EQ(check_governor(root.path(), {0}).outcome, Outcome::kPass);
  const CheckLine l = check_governor(root.path(), {0, 1});
  EXPECT_EQ(l.outcome, Outcome::kWarn);
  EXPECT_NE(l.found.find("CPU 1 schedutil"), std::string::npos) << l.found;
  EXPECT_NE(l.fix.find("cpu1/cpufreq/scaling_governor"), std::string::npos) << l.fix;
}

TEST(Governor, NoCpufreqPassesAndSaysSo) {
  testing::RootFolder root;
  const CheckLine l = check_governor(root.path(), {0, 1});
  EXPECT_EQ(l.outcome, Outcome::kPass);
  EXPECT_NE(l.found.find("no cpufreq"), std::string::npos);
}

}  // namespace
}  // namespace ema::firmware::system_check
