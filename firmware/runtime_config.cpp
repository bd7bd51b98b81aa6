#include "firmware/runtime_config.hpp"

#include "firmware/config.hpp"

namespace ema::firmware {

void read_runtime(std::optional<Section> s, ControllerConfig& c) {
  RuntimeConfig& r = c.runtime;
  r = RuntimeConfig{};
  if (!s) return;
  r.priority = s->integer_or("priority", r.priority, 0, 99);
  r.lock_memory = s->boolean_or("lock_memory", r.lock_memory);
  r.cpu = s->integer_or("cpu", r.cpu, -1, 1023);
  r.hold_cpu_dma_latency = s->boolean_or("hold_cpu_dma_latency", r.hold_cpu_dma_latency);
  s->finish();
}

}  // namespace ema::firmware
