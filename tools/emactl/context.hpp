// What every emactl subcommand shares: the bench configuration, the interface, the output form, and
// the exit statuses.
#pragma once

#include "firmware/config/config.hpp"

#include <cstdio>
#include <string>

namespace ema::tools::emactl {

/// Exit statuses of every subcommand (emactl --help lists them).
namespace exit_status {
inline constexpr int kOk = 0;
inline constexpr int kCheckFailed = 1;   ///< a check failed or a result was refused
inline constexpr int kUsage = 2;         ///< usage error, or an energizing command without --arm
inline constexpr int kConfig = 3;        ///< configuration refused
inline constexpr int kIo = 4;            ///< the interface, the tracker port or a file could not be used
inline constexpr int kSafety = 5;        ///< refused or stopped by a safety rule (another controller, an emergency, ...)
inline constexpr int kInterrupted = 8;   ///< SIGINT or SIGTERM: zero setpoints, then NMT stop
}  // namespace exit_status

struct Context {
  firmware::ControllerConfig cfg;
  std::string config_path;
  std::string interface_name;
  bool json = false;
};

/// Reads the bench configuration as the controller would ([sim] and [bench], the emulated bench's
/// sections, are accepted and ignored). Throws firmware::ConfigError.
firmware::ControllerConfig load_bench_config(const std::string& path);

/// JSON string literal of s.
std::string json_string(const std::string& s);
/// Shortest round-trip text of a double for JSON (null when not finite).
std::string json_number(double v);

}  // namespace ema::tools::emactl
