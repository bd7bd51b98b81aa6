#include "firmware/rt/ring_telemetry_sink.hpp"
#include "firmware/rt/telemetry_logger.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

namespace ema::firmware::rt {
namespace {

using namespace std::chrono_literals;

class VectorWriter final : public RecordWriter<int> {
 public:
  void write(const int& r) override { rows.push_back(r); }
  void flush() override { ++flushes; }
  std::vector<int> rows;
  int flushes = 0;
};

TEST(rt_Drain, HandsRecordsToTheCallbackInOrderUpToTheLimit) {
  SpscRing<int, 16> ring;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(ring.try_push(i));
  std::vector<int> got;
  EXPECT_EQ(drain(ring, [&](const int& r) { got.push_back(r); }, 4), 4u);
  EXPECT_EQ(drain(ring, [&](const int& r) { got.push_back(r); }), 6u);
  ASSERT_EQ(got.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(got[static_cast<std::size_t>(i)], i);
}

TEST(rt_TelemetryLogger, WritesEveryAcceptedRecordInOrderWhileTheProducerRuns) {
  // The producer paces itself below the logger's drain rate (the ring holds 1024, the logger drains every
  // 1 ms), pushing 3000 records; whatever was accepted reaches the writer in order, and accepted + dropped
  // == 3000 whatever the machine's load.
  auto ring = std::make_unique<SpscRing<int, 1024>>();
  VectorWriter w;
  TelemetryLogger<int, 1024> logger(*ring, w, TelemetryLoggerConfig{1ms});
  logger.start();
  int accepted = 0;
  for (int i = 0; i < 3000; ++i) {
    accepted += ring->try_push(i) ? 1 : 0;
    if (i % 100 == 99) std::this_thread::sleep_for(1ms);
  }
  logger.stop();
  EXPECT_EQ(static_cast<std::uint64_t>(accepted) + ring->dropped(), 3000u);
  ASSERT_EQ(w.rows.size(), static_cast<std::size_t>(accepted));
  EXPECT_EQ(logger.written(), static_cast<std::uint64_t>(accepted));
  for (std::size_t k = 1; k < w.rows.size(); ++k) EXPECT_LT(w.rows[k - 1], w.rows[k]);
  EXPECT_GE(w.flushes, 1);
}

TEST(rt_TelemetryLogger, StopDrainsWhatIsLeftAndTheDropsStayCounted) {
  // Nobody drains while 20 records go into 8 slots: 12 dropped. Stop writes the 8 that were kept.
  SpscRing<int, 8> ring;
  VectorWriter w;
  for (int i = 0; i < 20; ++i) (void)ring.try_push(i);
  EXPECT_EQ(ring.dropped(), 12u);
  TelemetryLogger<int, 8> logger(ring, w, TelemetryLoggerConfig{50ms});
  logger.start();
  logger.stop();
  ASSERT_EQ(w.rows.size(), 8u);
  EXPECT_EQ(w.rows.front(), 0);
  EXPECT_EQ(w.rows.back(), 7);
  EXPECT_EQ(ring.dropped(), 12u);
}

TEST(rt_RingTelemetrySink, TheLoopsRecordsReachTheLoggerThroughTheRing) {
  auto ring = std::make_unique<SpscRing<hal::TelemetryRecord, 4>>();
  RingTelemetrySink<4> sink(*ring);
  hal::TelemetryRecord r;
  for (int k = 0; k < 6; ++k) {
    r.t_ns = k * 1'000'000;
    r.u_tpm[0] = 1e-3 * k;
    sink.record(r);
  }
  // 4 slots: the first four cycles are kept, the last two dropped and counted.
  EXPECT_EQ(ring->dropped(), 2u);
  std::vector<std::int64_t> t;
  drain(*ring, [&](const hal::TelemetryRecord& x) { t.push_back(x.t_ns); });
  EXPECT_EQ(t, (std::vector<std::int64_t>{0, 1'000'000, 2'000'000, 3'000'000}));
}

}  // namespace
}  // namespace ema::firmware::rt
