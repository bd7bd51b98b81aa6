#include "tools/emactl/context.hpp"

#include "firmware/sim/scenario.hpp"

#include <cmath>

namespace ema::tools::emactl {

firmware::ControllerConfig load_bench_config(const std::string& path) {
  // A bench file may also describe its emulation ([sim], [bench]); emactl reads what the controller reads.
  const firmware::SectionReader ignore_bench{"bench", [](std::optional<firmware::Section>, const firmware::ControllerConfig&) {}};
  firmware::Scenario s = firmware::load_scenario(path, {}, {ignore_bench});
  if (!s.can.present) throw firmware::ConfigError(path + ": emactl needs a [can] section (the bench's CAN link)");
  return s;
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
    else o += c;
  }
  return o + "\"";
}

std::string json_number(double v) { return std::isfinite(v) ? firmware::number_text(v) : "null"; }

}  // namespace ema::tools::emactl
