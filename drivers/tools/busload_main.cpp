// ema-busload: worst-case CAN bus load of the coil link for 4, 8 and 16 coils, classic CAN and CAN FD,
// with the default periods (1 kHz loop, status every 20 ms, heartbeats every 100 ms, one node per coil).
#include "drivers/can/bus_load.hpp"
#include "drivers/can/can_link_config.hpp"

#include <cstdio>

int main() {
  using namespace ema::drivers::can;
  const CanLinkConfig defaults;
  // The default link with one node per coil, classic or FD.
  const auto input = [&defaults](int coils, bool fd) {
    BusLoadInput in = defaults.bus_load_input();
    in.coil_count = coils;
    in.node_count = coils;
    in.fd = fd;
    return in;
  };
  std::printf("| coils | nodes | bus | setpoints | SYNC | status | heartbeats | total (worst case) |\n");
  std::printf("| ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: |\n");
  for (const bool fd : {false, true}) {
    for (const int coils : {4, 8, 16}) {
      const BusLoad l = compute_bus_load(input(coils, fd));
      std::printf("| %d | %d | %s | %.2f %% | %.2f %% | %.2f %% | %.2f %% | %.2f %%%s |\n", coils, coils,
                  fd ? "CAN FD 1/5 Mbit/s" : "classic 1 Mbit/s", 100 * l.lines[0].load, 100 * l.lines[1].load,
                  100 * l.lines[2].load, 100 * (l.lines[3].load + l.lines[4].load), 100 * l.total,
                  l.total > kMaxBusLoad ? " (refused, > 70 %)" : "");
    }
  }
  std::printf("\n");
  for (const bool fd : {false, true}) {
    for (const int coils : {4, 8, 16}) {
      const BusLoadInput in = input(coils, fd);
      std::printf("%s\n", format_bus_load(in, compute_bus_load(in)).c_str());
    }
  }
  return 0;
}
