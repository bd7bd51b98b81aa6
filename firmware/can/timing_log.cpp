#include "firmware/can/timing_log.hpp"

namespace ema::firmware::can {

std::string timing_path(const std::string& log_path) {
  const std::string ext = ".csv";
  const bool has_ext = log_path.size() > ext.size() && log_path.compare(log_path.size() - ext.size(), ext.size(), ext) == 0;
  return (has_ext ? log_path.substr(0, log_path.size() - ext.size()) : log_path) + ".timing.csv";
}

}  // namespace ema::firmware::can
