// The bench's fault schedule file (bench/fault_schedule.hpp): every kind of line becomes its span on the
// right fault, in order; a bad line is refused naming the file, the line and the field.
#include "bench/fault_schedule.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

namespace {

using ema::bench::FaultSchedule;
using ema::bench::load_fault_schedule;

constexpr std::int64_t kS = 1'000'000'000;

std::string write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(bench_FaultSchedule, EveryKindBecomesItsSpanInOrder) {
  const FaultSchedule s = load_fault_schedule(write("all.sched",
                                                    "# t d kind\n"
                                                    "5 0.5 rx-corrupt\n"
                                                    "1 0.25 rx-corrupt   # earlier, given later\n"
                                                    "2 1 tx-corrupt\n"
                                                    "\n"
                                                    "3 0.5 heartbeat-stop 2\n"
                                                    "4 0.5 over-temperature 1\n"
                                                    "6 0.5 pre-operational 2\n"
                                                    "7 0.5 position-nan\n"
                                                    "8 0.5 position-offset -0.2\n"
                                                    "9 0.5 position-stop\n"));
  EXPECT_EQ(s.faults, 9);
  ASSERT_EQ(s.rx_corrupt.size(), 2U);
  EXPECT_EQ(s.rx_corrupt[0].from_ns, 1 * kS);
  EXPECT_EQ(s.rx_corrupt[0].to_ns, 1 * kS + kS / 4);
  EXPECT_EQ(s.rx_corrupt[1].from_ns, 5 * kS);
  ASSERT_EQ(s.tx_corrupt.size(), 1U);
  EXPECT_EQ(s.tx_corrupt[0].to_ns, 3 * kS);
  ASSERT_EQ(s.nodes.count(2), 1U);
  EXPECT_EQ(s.nodes.at(2).heartbeat_stop.size(), 1U);
  EXPECT_EQ(s.nodes.at(2).pre_operational.size(), 1U);
  EXPECT_EQ(s.nodes.at(1).over_temperature.size(), 1U);
  EXPECT_TRUE(s.nodes.at(1).heartbeat_stop.empty());
  ASSERT_EQ(s.position_offset.size(), 1U);
  EXPECT_DOUBLE_EQ(s.position_offset[0].value, -0.2);
  EXPECT_EQ(s.position_nan.size(), 1U);
  EXPECT_EQ(s.position_stop.size(), 1U);
}

std::string refusal(const std::string& line) {
  try {
    load_fault_schedule(write("bad.sched", "1 0.5 position-nan\n" + line + "\n"));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "accepted";
}

TEST(bench_FaultSchedule, ABadLineIsRefusedNamingTheFileTheLineAndTheField) {
  const std::string where = ::testing::TempDir() + "bad.sched:2: ";
  EXPECT_EQ(refusal("2 0.5 bus-of"), where +
            "unknown fault 'bus-of', expected one of rx-corrupt, tx-corrupt, heartbeat-stop NODE, over-temperature "
            "NODE, pre-operational NODE, position-nan, position-offset DX, position-stop");
  EXPECT_EQ(refusal("2 0.5 heartbeat-stop 0"), where + "NODE 0: expected a whole number in [1, 127]");
  EXPECT_EQ(refusal("2 -1 position-stop"), where + "D -1: expected a number in [0, 1e+06], not 0");
  EXPECT_EQ(refusal("2 0.5 position-offset 0"), where + "DX 0: expected a number in [-10, 10], not 0");
  EXPECT_EQ(refusal("2 0.5 position-stop now"), where + "'now' after the fault (T D position-stop ...)");
  EXPECT_EQ(refusal("2 0.5"), where + "expected T D KIND, KIND one of rx-corrupt, tx-corrupt, heartbeat-stop NODE, "
                                      "over-temperature NODE, pre-operational NODE, position-nan, position-offset DX, "
                                      "position-stop");
}

}  // namespace
