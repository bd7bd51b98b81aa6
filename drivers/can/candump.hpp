// Frames as text in the candump log format ("(1.000000) vcan0 201#0102..", FD "200##1<data>"), the
// format can-utils and python-can read and write. Tools and tests only (allocates).
#pragma once

#include "drivers/can/frame.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace ema::drivers::can {

/// One candump log line for f (FD frames with the bit-rate-switch flag).
std::string format_candump(const Frame& f, double timestamp_s, std::string_view interface_name);

/// The frame of a candump log line, or nullopt when the line is not one (extended, remote or error
/// frames included: the protocol uses none of them).
std::optional<Frame> parse_candump(std::string_view line);

}  // namespace ema::drivers::can
