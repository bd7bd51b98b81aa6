// propagate() and add_measurement() allocate nothing: a counting global operator new, and Eigen's
// own check (EIGEN_RUNTIME_NO_MALLOC, defined for this program and the estimator sources built into it).
#include "control/estimation/ekf_state_estimator.hpp"
#include "plant_sim.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ema::control::estimation {
namespace {

TEST(EstimatorNoAlloc, CountingOperatorNewSeesAllocations) {
  const long before = g_allocations.load();
  auto probe = std::make_unique<int>(1);
  EXPECT_EQ(g_allocations.load() - before, 1);
}

TEST(EstimatorNoAlloc, PropagateAndAddMeasurementDoNotAllocate) {
  testing::SimSettings s;
  s.axes = 3;
  s.latency_ns = 30'000'000;  // the deepest rollback supported
  s.meas_period_ns = 5'000'000;
  testing::PlantSim sim(s, 3u);
  auto est = std::make_unique<EkfStateEstimator>(EstimatorConfig{});
  est->reset(sim.capture());
  AxisVector u = testing::test_gradient(0.0);
  // Frames are generated (std::deque may allocate) outside the measured calls.
  long calls = 0;
  long during = 0;
  for (int k = 1; k <= 500; ++k) {
    sim.step(u);
    const std::optional<PositionMeasurement> m = sim.arrived();
    const long before = g_allocations.load();
    Eigen::internal::set_is_malloc_allowed(false);
    est->propagate(sim.now_ns(), u);
    if (m) {
      est->add_measurement(*m);
      ++calls;
    }
    Eigen::internal::set_is_malloc_allowed(true);
    during += g_allocations.load() - before;
    u = testing::test_gradient(to_seconds(sim.now_ns()));
  }
  EXPECT_GT(calls, 90);  // 200 Hz over 0.5 s, less the first 30 ms of latency
  EXPECT_EQ(during, 0);
  EXPECT_GT(est->health().accepted, 90u);
}

}  // namespace
}  // namespace ema::control::estimation
