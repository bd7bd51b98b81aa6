// The settings tables as text: the README's key table (Markdown) and --check-config's list of what was
// read. Start-up only.
#pragma once

#include "firmware/config/config_reader.hpp"
#include "firmware/config/setting.hpp"

#include <span>
#include <string>
#include <vector>

namespace ema::firmware {

/// One Markdown table of settings: key, kind, default, allowed values, unit, meaning.
std::string settings_markdown(std::span<const Setting* const> settings);

/// Every value read, one line each: "  plant.radius_m = 0.00025 m", defaults marked "(default)".
std::string values_text(const std::vector<SettingValue>& values);

}  // namespace ema::firmware
