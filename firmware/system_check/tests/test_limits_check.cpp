#include "firmware/system_check/limits_check.hpp"
#include "root_folder.hpp"

#include <gtest/gtest.h>
#include <linux/capability.h>

namespace ema::firmware::system_check {
namespace {

constexpr std::uint64_t kMiB = 1024 * 1024;

RuntimeConfig asking(int priority, bool lock) {
  RuntimeConfig r;
  r.priority = priority;
  r.lock_memory = lock;
  return r;
}

TEST(RtPriority, LimitAtThePriorityPassesOneBelowFails) {
  ProcessFacts p;
  p.rtprio_limit = 80;
  EXPECT_EQ(check_rt_priority(p, asking(80, false)).outcome, Outcome::kPass);
  p.rtprio_limit = 79;
  const CheckLine l = check_rt_priority(p, asking(80, false));
  EXPECT_EQ(l.outcome, Outcome::kFail);
  EXPECT_NE(l.fix.find("LimitRTPRIO=80"), std::string::npos) << l.fix;
}

TEST(RtPriority, CapSysNicePassesWithoutALimit) {
  ProcessFacts p;
  p.capabilities = std::uint64_t{1} << CAP_SYS_NICE;
  EXPECT_EQ(check_rt_priority(p, asking(99, false)).outcome, Outcome::kPass);
}

TEST(RtPriority, UnlimitedPasses) {
  ProcessFacts p;
  p.rtprio_limit = kUnlimited;
  EXPECT_EQ(check_rt_priority(p, asking(99, false)).outcome, Outcome::kPass);
}

TEST(RtPriority, DefaultPolicyAsksNothing) {
  EXPECT_EQ(check_rt_priority(ProcessFacts{}, asking(0, false)).outcome, Outcome::kPass);
}

TEST(Memlock, FiniteLimitBelowTheMappingFails) {
  // mlockall(MCL_CURRENT) needs the whole current mapping (VmSize) under the limit: 8 MiB < 30 MiB.
  ProcessFacts p;
  p.memlock_limit_bytes = 8 * kMiB;
  p.mapped_bytes = 30 * kMiB;
  const CheckLine l = check_memlock(p, asking(0, true));
  EXPECT_EQ(l.outcome, Outcome::kFail);
  EXPECT_NE(l.fix.find("LimitMEMLOCK=infinity"), std::string::npos);
}

TEST(Memlock, FiniteLimitAboveTheMappingWarns) {
  ProcessFacts p;
  p.memlock_limit_bytes = 64 * kMiB;
  p.mapped_bytes = 30 * kMiB;
  EXPECT_EQ(check_memlock(p, asking(0, true)).outcome, Outcome::kWarn);
}

TEST(Memlock, UnlimitedOrCapIpcLockPasses) {
  ProcessFacts p;
  p.memlock_limit_bytes = kUnlimited;
  p.mapped_bytes = 30 * kMiB;
  EXPECT_EQ(check_memlock(p, asking(0, true)).outcome, Outcome::kPass);
  p.memlock_limit_bytes = 0;
  p.capabilities = std::uint64_t{1} << CAP_IPC_LOCK;
  EXPECT_EQ(check_memlock(p, asking(0, true)).outcome, Outcome::kPass);
}

TEST(Memlock, NotAskedPassesWhateverTheLimit) {
  ProcessFacts p;
  p.mapped_bytes = 30 * kMiB;
  EXPECT_EQ(check_memlock(p, asking(0, false)).outcome, Outcome::kPass);
}

TEST(ProcessFactsReader, ReadsCapabilitiesMappingAndCpusFromTheStatusFile) {
  testing::RootFolder root;
  // CapEff 0x804000 is bits 14 (CAP_IPC_LOCK) and 23 (CAP_SYS_NICE); 2048 kB is 2 MiB.
  root.write("/proc/self/status", "VmSize:\t    2048 kB\nCapEff:\t0000000000804000\nCpus_allowed_list:\t0-1,3\n");
  const ProcessFacts p = read_process_facts(root.path());
  EXPECT_EQ(p.capabilities, (std::uint64_t{1} << CAP_IPC_LOCK) | (std::uint64_t{1} << CAP_SYS_NICE));
  EXPECT_EQ(p.mapped_bytes, 2 * kMiB);
  EXPECT_EQ(p.cpus_allowed, (std::vector<int>{0, 1, 3}));
}

TEST(DmaLatency, MissingDeviceWarnsWhenAsked) {
  testing::RootFolder root;
  RuntimeConfig r;
  r.hold_cpu_dma_latency = true;
  EXPECT_EQ(check_dma_latency(root.path(), r).outcome, Outcome::kWarn);
  r.hold_cpu_dma_latency = false;
  EXPECT_EQ(check_dma_latency(root.path(), r).outcome, Outcome::kPass);
}

TEST(DmaLatency, WritableFilePasses) {
  testing::RootFolder root;
  root.write("/dev/cpu_dma_latency", "");
  EXPECT_EQ(check_dma_latency(root.path(), RuntimeConfig{}).outcome, Outcome::kPass);
}

}  // namespace
}  // namespace ema::firmware::system_check
