// The decoded telemetry as the page reads it: one JSON object per datagram, and the monitor's status.
#pragma once

#include "drivers/telemetry/telemetry_datagram.hpp"
#include "tools/monitor/stream_receiver.hpp"

#include <string>

namespace ema::monitor {

/// Name of a supervisor state (firmware/supervisor.hpp), "state N" for one this monitor does not know.
std::string state_name(unsigned state);

/// {"type":"sample"|"event", "session", "seq", "t_s", ...}: the fields of docs/telemetry.md with the
/// arrays cut to the axes and coils carried, fault bits also as names; NaN (a figure the HAL cannot
/// give) as null. d must be accepted (d.ok()).
std::string to_json(const drivers::telemetry::Decoded& d);

/// {"type":"status", ...}: whether datagrams arrive, how long since the last one, the session, the
/// restarts seen, and the counters.
std::string status_json(const StreamCounters& c, bool receiving, double silence_s, bool restarted_recently,
                        unsigned clients);

}  // namespace ema::monitor
