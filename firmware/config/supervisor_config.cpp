#include "firmware/config/supervisor_config.hpp"

#include "firmware/config/config.hpp"
#include "firmware/config/settings.hpp"

#include <algorithm>

namespace ema::firmware {

namespace supervisor = settings::supervisor;

void read_supervisor(std::optional<Section> s, ControllerConfig& c) {
  SupervisorConfig& v = c.supervisor;
  v = SupervisorConfig{};
  // Default stale limit: three tracker periods, but never below 50 ms (docs/physics.md section 4, Sensing).
  v.position_timeout_s = std::max(3.0 / c.kalman.measurement_rate_hz, 0.05);
  if (!s) return;
  v.position_timeout_s = s->number_or(supervisor::position_timeout_s, v.position_timeout_s);
  if (s->has(supervisor::workspace_min_m) || s->has(supervisor::workspace_max_m)) {
    const auto n = static_cast<std::size_t>(c.axes);
    const auto lo = s->numbers(supervisor::workspace_min_m, n, n);
    const auto hi = s->numbers(supervisor::workspace_max_m, n, n);
    for (std::size_t k = 0; k < n; ++k) {
      if (!(lo[k] < hi[k])) {
        const std::string i = "[" + std::to_string(k) + "]";
        s->fail(supervisor::workspace_max_m, i + " = " + number_text(hi[k]) + ": allowed greater than " +
                                                 s->key_path(supervisor::workspace_min_m.key) + " " + i + " = " +
                                                 number_text(lo[k]) + " (axis " + std::to_string(k) +
                                                 "; the workspace box would be empty)");
      }
      v.workspace_min_m[static_cast<int>(k)] = lo[k];
      v.workspace_max_m[static_cast<int>(k)] = hi[k];
    }
  }
  v.joystick_timeout_s = s->number(supervisor::joystick_timeout_s);
  v.e2e_fault_count = s->integer(supervisor::e2e_fault_count);
  v.e2e_window_s = s->number(supervisor::e2e_window_s);
  v.overrun_fault_count = s->integer(supervisor::overrun_fault_count);
  v.position_frozen_frames = s->integer(supervisor::position_frozen_frames);
  s->finish();
}

}  // namespace ema::firmware
