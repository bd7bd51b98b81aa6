// Pre-flight: is the running kernel PREEMPT_RT?
#pragma once

#include "firmware/system_check/check_line.hpp"

#include <string>

namespace ema::firmware::system_check {

/// PREEMPT_RT kernels have /sys/kernel/realtime reading 1 (under root) and name PREEMPT_RT in their
/// version string (uname -v). Either is taken as PREEMPT_RT; neither is a warning: a stock kernel runs
/// the loop, but its wake-up latency has millisecond spikes, the size of a 1 kHz loop's period.
CheckLine check_preempt_rt(const std::string& root, const std::string& uname_version);

/// The running kernel's version string (uname -v).
std::string running_kernel_version();

}  // namespace ema::firmware::system_check
