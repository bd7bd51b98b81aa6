// Simulation speed: simulated seconds per wall second of a shipped scenario in virtual time (the whole
// stack: plant RK4 at the loop period, tracker, EKF, shaper, GLC, cap, allocation, loop, summary).
#include "firmware/sim/scenario.hpp"
#include "firmware/sim/sim_session.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace {

void BM_SimulateScenario(benchmark::State& state, const std::string& file) {
  const ema::firmware::Scenario cfg = ema::firmware::load_scenario(std::string(EMA_CONFIG_DIR) + "/" + file);
  for (auto _ : state) benchmark::DoNotOptimize(ema::firmware::run_simulation(cfg).rms_error_m);
  // Simulated seconds per wall second: iterations x duration / elapsed, as a rate counter.
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(cfg.sim.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_SimulateScenario, feasible_eq29_1d, std::string("feasible_eq29_1d.toml"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateScenario, feasible_eq29_2d, std::string("feasible_eq29_2d.toml"))
    ->Unit(benchmark::kMillisecond);

}  // namespace
