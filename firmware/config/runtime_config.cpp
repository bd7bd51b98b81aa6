#include "firmware/config/runtime_config.hpp"

#include "firmware/config/config.hpp"
#include "firmware/config/settings.hpp"

namespace ema::firmware {

namespace runtime = settings::runtime;

void read_runtime(std::optional<Section> s, ControllerConfig& c) {
  RuntimeConfig& r = c.runtime;
  r = RuntimeConfig{};
  if (!s) return;
  r.priority = s->integer(runtime::priority);
  r.lock_memory = s->boolean(runtime::lock_memory);
  r.cpu = s->integer(runtime::cpu);
  r.hold_cpu_dma_latency = s->boolean(runtime::hold_cpu_dma_latency);
  r.require_clock_sync = s->boolean(runtime::require_clock_sync);
  s->finish();
}

}  // namespace ema::firmware
