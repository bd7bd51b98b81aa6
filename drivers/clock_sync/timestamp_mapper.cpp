#include "drivers/clock_sync/timestamp_mapper.hpp"

namespace ema::drivers::clock_sync {

std::optional<ClockMode> parse_clock_mode(std::string_view word) {
  if (word == "same") return ClockMode::kSame;
  if (word == "realtime") return ClockMode::kRealtime;
  if (word == "estimated") return ClockMode::kEstimated;
  return std::nullopt;
}

const char* to_string(ClockMode m) {
  switch (m) {
    case ClockMode::kSame: return "same";
    case ClockMode::kRealtime: return "realtime";
    case ClockMode::kEstimated: return "estimated";
  }
  return "?";
}

}  // namespace ema::drivers::clock_sync
