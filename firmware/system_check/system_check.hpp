// The board's pre-flight (ema-controller --check-system FILE): every check of this folder against the
// configuration the controller will run with, one line each. It energizes nothing and opens nothing the
// controller would keep (the CAN link is read over netlink, the port is bound and released at once).
#pragma once

#include "firmware/config/config.hpp"
#include "firmware/system_check/check_line.hpp"

#include <string>
#include <vector>

namespace ema::firmware::system_check {

/// The lines for cfg (a configuration of the CAN HAL: it needs [can]), in this order: kernel, rt
/// priority, memory lock, cpu dma latency, cpu isolation, cpu governor, the CAN link's lines, joystick,
/// position port, clock discipline. root prefixes the /sys, /proc and /dev paths read ("" on the board).
std::vector<CheckLine> check_system(const ControllerConfig& cfg, const std::string& root = "");

/// One formatted line per check, then the tally line.
std::string format_report(const std::vector<CheckLine>& lines);

}  // namespace ema::firmware::system_check
