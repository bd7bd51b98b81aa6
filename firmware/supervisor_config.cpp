#include "firmware/supervisor_config.hpp"

#include "firmware/config.hpp"

namespace ema::firmware {

void read_supervisor(std::optional<Section> s, ControllerConfig& c) {
  c.supervisor = SupervisorConfig{};
  if (!s) return;
  c.supervisor.present = true;
  s->finish();
}

}  // namespace ema::firmware
