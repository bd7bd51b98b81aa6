#include "bench/bench_config.hpp"

namespace ema::bench {
namespace {

void read_bench(std::optional<firmware::Section> b, int coils, BenchCoilConfig& out) {
  const auto n = static_cast<std::size_t>(coils);
  if (!b) {
    // Defaults: 1 mH, 1 ohm per coil (time constant 1 ms, a fast current-regulated amplifier).
    out.inductance_h.assign(n, 1e-3);
    out.resistance_ohm.assign(n, 1.0);
    return;
  }
  out.inductance_h = b->numbers("coil_inductance_h", firmware::Range::positive(10.0), n, n);
  out.resistance_ohm = b->numbers("coil_resistance_ohm", firmware::Range::positive(1e3), n, n);
  out.temperature_c = b->number_or("temperature_c", 35.0, firmware::Range::closed(-40.0, 120.0));
  out.supply_v = b->number_or("supply_v", 48.0, firmware::Range::closed(0.0, 63.75));
  b->finish();
}

}  // namespace

BenchScenario load_bench_scenario(const std::string& path) {
  BenchScenario b;
  firmware::SectionReader bench_reader{"bench", [&b](std::optional<firmware::Section> s, const firmware::ControllerConfig& c) {
                                         read_bench(std::move(s), static_cast<int>(c.actuation.cols()), b.bench);
                                       }};
  static_cast<firmware::Scenario&>(b) = firmware::load_scenario(path, {}, {bench_reader});
  if (!b.can.present || !b.has_sim)
    throw firmware::ConfigError(path + ": the emulated bench needs a [can] and a [sim] section");
  return b;
}

}  // namespace ema::bench
