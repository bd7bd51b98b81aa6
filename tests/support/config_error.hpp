// The message with which load_scenario() refuses a configuration file, for tests of its errors.
#pragma once

#include "firmware/sim/scenario.hpp"
#include "firmware/config/config_reader.hpp"

#include <string>

namespace ema::testing {

/// ConfigError::what() of loading path, or "" when the file is accepted.
inline std::string config_error(const std::string& path) {
  try {
    firmware::load_scenario(path);
  } catch (const firmware::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace ema::testing
