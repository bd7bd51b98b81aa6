#include "firmware/config/law_config.hpp"

#include "firmware/config/config.hpp"
#include "firmware/config/settings.hpp"

namespace ema::firmware {

void read_control_law(std::optional<Section> s, ControllerConfig& c) {
  c.law = LawConfig{};
  const std::optional<control::PidGains> pid = control::derive_pid_gains(c.plant, c.gains);
  if (pid) c.law.pid = *pid;
  if (!s) return;
  const std::string law = s->choice(settings::control_section::law);
  if (law == "pid") {
    if (!pid)
      s->fail("law", "= \"pid\": no PID gains for the same bandwidth as the GLC: the plant needs drag (a1 < 0) "
                     "and authority (a5 > 0), and the GLC tuning a finite closed-loop bandwidth");
    c.law.law = control::ControlLawKind::kPid;
  }
  s->finish();
}

}  // namespace ema::firmware
