// End to end on the board's path: the running loop records through RingTelemetrySink, the logger thread
// drains the ring into CsvRecordWriter, and the file has the run-log columns and one row per kept cycle.
#include "firmware/rt/csv_record_writer.hpp"
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/rt/ring_telemetry_sink.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

namespace ema::firmware::rt {
namespace {

class RecordingTask final : public CycleTask {
 public:
  explicit RecordingTask(hal::TelemetrySink& sink) : sink_(sink) {
    record_.axes = 1;
    record_.coils = 2;
  }
  void cycle(const CycleInfo& info) override {
    record_.t_ns = static_cast<std::int64_t>(info.index) * 1'000'000;
    record_.y_m[0] = 1e-3;
    record_.yd_m[0] = 1.5e-3;
    record_.current_a[0] = 0.25;
    sink_.record(record_);
  }

 private:
  hal::TelemetrySink& sink_;
  hal::TelemetryRecord record_;
};

TEST(rt_CsvTelemetry, TheLoggerThreadWritesTheRunLogFromTheRing) {
  const std::string path = ::testing::TempDir() + "rt_csv_telemetry_" + std::to_string(::getpid()) + ".csv";
  auto ring = std::make_unique<TelemetryRing>();
  RingTelemetrySink<kTelemetryRingCapacity> sink(*ring);
  std::uint64_t dropped = 0;
  {
    CsvLog log(path, 1, 2);
    CsvRecordWriter writer(log);
    TelemetryLogger<hal::TelemetryRecord, kTelemetryRingCapacity> logger(*ring, writer);
    logger.start();
    RecordingTask task(sink);
    RunnerConfig c;
    c.period_ns = 1'000'000;
    c.max_cycles = 100;
    c.rt.priority = 0;
    c.rt.lock_memory = false;
    c.rt.hold_cpu_dma_latency = false;
    auto runner = std::make_unique<FixedRateRunner>(c, task);
    std::atomic<bool> stop{false};
    runner->run(stop);
    logger.stop();
    dropped = ring->dropped();
    EXPECT_EQ(logger.written() + dropped, 100u);
    log.close();
  }
  std::ifstream in(path);
  std::string header;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header.rfind("t_s,y0_m,yhat0_m,yd0_m,e0_m,v0_mps,vhat0_mps,vf0_mps,", 0), 0u) << header;
  EXPECT_NE(header.find(",i0_a,i1_a"), std::string::npos) << header;
  std::string row;
  std::size_t rows = 0;
  std::string second;
  while (std::getline(in, row)) {
    if (rows == 1) second = row;
    ++rows;
  }
  EXPECT_EQ(rows + dropped, 100u);
  // Cycle 1 at 1 ms: the law used y = 1 mm with y_d = 1.5 mm. The board has no truth, so the true position,
  // the true error and (after the velocity estimate) the true velocity and flow are empty, never the estimate.
  EXPECT_EQ(second.rfind("0.001000,,0.001,0.0015,,,", 0), 0u) << second;
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ema::firmware::rt
