// ema-bench-sim: the emulated bench on a real CAN interface (bench/emulated_bench.hpp), from the same
// scenario file as the controller. Fault injection by option (bench/options.hpp).
//
// Exit status: 0 after a normal end, 1 when the interface, the UDP socket or the truth log cannot be
// used, 2 usage error, 3 configuration refused.
#include "bench/bench_config.hpp"
#include "bench/bench_truth.hpp"
#include "bench/emulated_bench.hpp"
#include "bench/options.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  using namespace ema;
  const bench::Options o = bench::parse_options(argc, argv);
  bench::BenchScenario cfg;
  try {
    cfg = bench::load_bench_scenario(o.scenario);
    if (o.bench_truth) cfg.truth = bench::load_bench_truth(*o.bench_truth, cfg);
  } catch (const firmware::ConfigError& e) {
    std::fprintf(stderr, "ema-bench-sim: configuration refused: %s\n", e.what());
    return 3;
  }
  try {
    bench::EmulatedBench emulated(cfg, o);
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    emulated.run(g_stop);
    emulated.report();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ema-bench-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
