// ns per loop cycle of the estimator, 3 axes: propagate() every cycle, add_measurement() when a frame
// arrives, at the tracker rate and latency given as arguments (rate Hz, latency ms).
#include "control/estimation/ekf_state_estimator.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <memory>

namespace {

using ema::control::AxisVector;
using ema::control::PositionMeasurement;
using ema::control::estimation::EkfStateEstimator;
using ema::control::estimation::EstimatorConfig;

void BM_EstimatorCycle(benchmark::State& state) {
  const auto rate_hz = state.range(0);
  const std::int64_t latency_ns = state.range(1) * 1'000'000;
  const std::int64_t loop_ns = 1'000'000;
  const std::int64_t frame_ns = 1'000'000'000 / rate_hz;
  auto est = std::make_unique<EkfStateEstimator>(EstimatorConfig{});
  PositionMeasurement m;
  est->reset(m);
  const AxisVector u = AxisVector::Constant(1e-3);
  std::int64_t now = 0;
  std::uint32_t seq = 0;
  for (auto _ : state) {
    now += loop_ns;
    est->propagate(now, u);
    if (now % frame_ns == 0 && now > latency_ns) {
      // A frame taken latency_ns ago, on the robot's path (3 mm/s drift), with small deterministic
      // noise so that it passes the gate.
      m.timestamp_ns = now - latency_ns;
      const double t = static_cast<double>(m.timestamp_ns) * 1e-9;
      m.position_m = AxisVector::Constant(3e-3 * t + 5e-6 * std::sin(1e3 * t));
      m.sequence = ++seq;
      benchmark::DoNotOptimize(est->add_measurement(m));
    }
    benchmark::DoNotOptimize(est->estimate());
  }
  state.counters["accepted"] = static_cast<double>(est->health().accepted);
}
BENCHMARK(BM_EstimatorCycle)->Args({100, 10})->Args({200, 30})->Args({20, 0});

}  // namespace

BENCHMARK_MAIN();
