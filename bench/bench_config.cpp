#include "bench/bench_config.hpp"

#include "bench/bench_settings.hpp"

namespace ema::bench {
namespace {

void read_bench(std::optional<firmware::Section> b, int coils, BenchCoilConfig& out) {
  const auto n = static_cast<std::size_t>(coils);
  if (!b) {
    // The defaults of the table: 1 mH and 1 ohm per coil (time constant 1 ms, a fast current-regulated
    // amplifier).
    out.inductance_h.assign(n, settings::bench::coil_inductance_h.fallback);
    out.resistance_ohm.assign(n, settings::bench::coil_resistance_ohm.fallback);
    return;
  }
  out.inductance_h = b->numbers(settings::bench::coil_inductance_h, n, n);
  out.resistance_ohm = b->numbers(settings::bench::coil_resistance_ohm, n, n);
  out.temperature_c = b->number(settings::bench::temperature_c);
  out.supply_v = b->number(settings::bench::supply_v);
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
