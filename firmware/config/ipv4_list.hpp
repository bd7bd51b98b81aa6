// IPv4 addresses in the configuration: one ("127.0.0.1") or a comma-separated list ("127.0.0.1, 10.0.0.7").
#pragma once

#include <string>
#include <vector>

namespace ema::firmware {

/// True when text is a dotted-quad IPv4 address.
bool is_ipv4(const std::string& text);

/// The entries of a comma-separated list, spaces removed and empty entries dropped ("" gives none).
std::vector<std::string> split_ipv4_list(const std::string& text);

}  // namespace ema::firmware
