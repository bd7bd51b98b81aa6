#include "firmware/supervisor_config.hpp"

#include "firmware/config.hpp"

#include <algorithm>

namespace ema::firmware {

void read_supervisor(std::optional<Section> s, ControllerConfig& c) {
  SupervisorConfig& v = c.supervisor;
  v = SupervisorConfig{};
  // Default stale limit: three tracker periods, but never below 50 ms (DESIGN.md: "older than 3 of its
  // periods, or 50 ms").
  v.position_timeout_s = std::max(3.0 / c.kalman.measurement_rate_hz, 0.05);
  if (!s) return;
  v.position_timeout_s = s->number_or("position_timeout_s", v.position_timeout_s, Range{0.001, 10.0, false, false});
  if (s->has("workspace_min_m") || s->has("workspace_max_m")) {
    const auto n = static_cast<std::size_t>(c.axes);
    const auto lo = s->numbers("workspace_min_m", Range{-10.0, 10.0, false, false}, n, n);
    const auto hi = s->numbers("workspace_max_m", Range{-10.0, 10.0, false, false}, n, n);
    for (std::size_t k = 0; k < n; ++k) {
      if (!(lo[k] < hi[k]))
        s->fail("workspace_max_m", "[" + std::to_string(k) + "] must exceed workspace_min_m[" + std::to_string(k) + "]");
      v.workspace_min_m[static_cast<int>(k)] = lo[k];
      v.workspace_max_m[static_cast<int>(k)] = hi[k];
    }
  }
  v.joystick_timeout_s = s->number_or("joystick_timeout_s", v.joystick_timeout_s, Range{0.001, 10.0, false, false});
  v.e2e_fault_count = s->integer_or("e2e_fault_count", v.e2e_fault_count, 1, 100000);
  v.e2e_window_s = s->number_or("e2e_window_s", v.e2e_window_s, Range{0.001, 100.0, false, false});
  v.overrun_fault_count = s->integer_or("overrun_fault_count", v.overrun_fault_count, 1, 1000);
  s->finish();
}

}  // namespace ema::firmware
