#include "firmware/config/telemetry_config.hpp"

#include "firmware/config/config.hpp"
#include "firmware/config/settings.hpp"

#include <arpa/inet.h>

#include <algorithm>

namespace ema::firmware {

namespace telemetry = settings::telemetry;

void read_telemetry(std::optional<Section> s, ControllerConfig& c) {
  TelemetryConfig& t = c.telemetry;
  t = TelemetryConfig{};
  if (!s) return;
  t.enabled = s->boolean(telemetry::enabled);
  t.destination = s->text(telemetry::destination);
  in_addr probe{};
  if (inet_pton(AF_INET, t.destination.c_str(), &probe) != 1)
    s->fail(telemetry::destination, "= \"" + t.destination + "\": not an IPv4 address (for example \"127.0.0.1\")");
  t.port = static_cast<std::uint16_t>(s->integer(telemetry::port));
  // A sample is a cycle: more samples than cycles cannot be sent.
  t.rate_hz = s->number(telemetry::rate_hz, Range::closed(1.0, std::min(1000.0, c.rate_hz)),
                        "at most loop.rate_hz = " + number_text(c.rate_hz));
  s->finish();
}

}  // namespace ema::firmware
