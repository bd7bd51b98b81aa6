// ema-controller --events FILE: the event log as a table, one line per event (docs/event-log.md).
#pragma once

#include "firmware/event_log/event_log.hpp"

#include <string>
#include <vector>

namespace ema::firmware {

/// The header and one line per row: seq, run, loop time [s], UTC (ISO 8601, ms), kind, subject, detail and
/// the figures with their names and units.
std::string format_event_table(const std::vector<EventRow>& rows);

/// The figures of one row as "name value unit" pairs, by kind and fault (docs/event-log.md).
std::string format_figures(const EventRow& r);

}  // namespace ema::firmware
