#include "firmware/system_check/sysfs.hpp"
#include "root_folder.hpp"

#include <gtest/gtest.h>

namespace ema::firmware::system_check {
namespace {

TEST(CpuList, RangesAndSinglesExpandSorted) {
  // "0-2,5,7-8" is CPUs 0, 1, 2, then 5, then 7, 8.
  EXPECT_EQ(parse_cpu_list("7-8,0-2,5\n"), (std::vector<int>{0, 1, 2, 5, 7, 8}));
}

TEST(CpuList, EmptyTextIsTheEmptyList) { EXPECT_EQ(parse_cpu_list(""), std::vector<int>{}); }

TEST(CpuList, MalformedIsRefused) {
  EXPECT_FALSE(parse_cpu_list("3-1"));
  EXPECT_FALSE(parse_cpu_list("a"));
  EXPECT_FALSE(parse_cpu_list("1,,2"));
}

TEST(CpuList, FormatJoinsRuns) {
  EXPECT_EQ(format_cpu_list({0, 1, 2, 5, 7, 8}), "0-2,5,7-8");
  EXPECT_EQ(format_cpu_list({}), "none");
}

TEST(StatusField, ReadsTheValueAfterTheColonAndBlanks) {
  testing::RootFolder root;
  root.write("/proc/self/status", "Name:\tx\nVmSize:\t   2048 kB\nCapEff:\t0000000000800000\n");
  EXPECT_EQ(status_field(root.path(), "/proc/self/status", "VmSize"), "2048 kB");
  EXPECT_EQ(status_field(root.path(), "/proc/self/status", "CapEff"), "0000000000800000");
  EXPECT_FALSE(status_field(root.path(), "/proc/self/status", "Cap"));  // a prefix of a key is not the key
}

TEST(FirstLine, MissingFileIsNullopt) {
  testing::RootFolder root;
  EXPECT_FALSE(read_first_line(root.path(), "/sys/kernel/realtime"));
}

}  // namespace
}  // namespace ema::firmware::system_check
