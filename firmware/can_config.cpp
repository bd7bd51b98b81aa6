#include "firmware/can_config.hpp"

#include "firmware/config.hpp"

namespace ema::firmware {

void read_can(std::optional<Section> s, ControllerConfig& c) {
  c.can = CanConfig{};
  if (!s) return;
  c.can.present = true;
  s->finish();
}

}  // namespace ema::firmware
