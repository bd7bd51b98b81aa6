// The [runtime] section: how the real-time thread runs on the board (firmware/rt/).
#pragma once

#include "firmware/config/config_reader.hpp"

#include <optional>

namespace ema::firmware {

struct ControllerConfig;

struct RuntimeConfig {
  int priority = 80;                  ///< SCHED_FIFO priority 1..99; 0 keeps the default policy
  bool lock_memory = true;            ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;                       ///< CPU to pin the loop thread to; -1 leaves the affinity alone
  bool hold_cpu_dma_latency = true;   ///< keep /dev/cpu_dma_latency at 0 us while running
  bool require_clock_sync = false;    ///< the pre-flight fails while the kernel clock is unsynchronised
};

/// Reads [runtime] (optional: the defaults above when absent) into c.runtime.
void read_runtime(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
