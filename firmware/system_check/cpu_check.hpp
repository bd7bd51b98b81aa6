// Pre-flight: the loop's CPU (runtime.cpu) against the isolated CPUs, and the cpufreq governor of every
// CPU the loop may run on.
#pragma once

#include "firmware/config/runtime_config.hpp"
#include "firmware/system_check/check_line.hpp"

#include <string>
#include <vector>

namespace ema::firmware::system_check {

/// runtime.cpu against root + /sys/devices/system/cpu/{online,isolated} and the CPUs this process may
/// use (allowed, from Cpus_allowed_list; empty = unknown). A CPU that is offline or outside the allowed
/// set refuses the affinity: fail. A CPU that is not isolated shares its time with everything else:
/// warn. runtime.cpu = -1 with isolated CPUs leaves them unused: warn; with none: pass.
CheckLine check_cpu_isolation(const std::string& root, const RuntimeConfig& r, const std::vector<int>& allowed);

/// The CPUs the loop may run on: runtime.cpu, or every allowed CPU (every online CPU when allowed is
/// empty) when it is -1.
std::vector<int> loop_cpus(const std::string& root, const RuntimeConfig& r, const std::vector<int>& allowed);

/// root + /sys/devices/system/cpu/cpuN/cpufreq/scaling_governor of each CPU: performance passes; another
/// governor changes the frequency under the loop: warn. No cpufreq at all (a fixed clock, a virtual
/// machine): pass, saying so.
CheckLine check_governor(const std::string& root, const std::vector<int>& cpus);

}  // namespace ema::firmware::system_check
