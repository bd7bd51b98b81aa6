#include "firmware/law_config.hpp"

#include "firmware/config.hpp"

namespace ema::firmware {

void read_control_law(std::optional<Section> s, ControllerConfig& c) {
  c.law = LawConfig{};
  if (!s) return;
  s->choice_or("law", "glc", {"glc"});
  s->finish();
}

}  // namespace ema::firmware
