// Pre-flight: is the board's clock disciplined (NTP, PTP), as the kernel reports it through adjtimex?
#pragma once

#include "firmware/system_check/check_line.hpp"

namespace ema::firmware::system_check {

/// What adjtimex(2) reports with no change requested.
struct ClockState {
  bool synchronised = false;   ///< the return value is not TIME_ERROR and STA_UNSYNC is clear
  long max_error_us = 0;       ///< [us] the kernel's maximum error estimate
  long est_error_us = 0;       ///< [us] the kernel's estimated error
};

/// The kernel's clock state now. When adjtimex fails, reported unsynchronised.
ClockState read_clock_state();

/// runtime.require_clock_sync: when true, an unsynchronised clock fails (the tracker's timestamps cannot
/// be trusted against it); when false the line passes and states what the kernel reports.
CheckLine check_clock_sync(const ClockState& state, bool required);

}  // namespace ema::firmware::system_check
