#include "tools/emactl/decode.hpp"

#include "drivers/can/candump.hpp"
#include "drivers/can/frame_signals.hpp"
#include "firmware/config/config_reader.hpp"

#include <cstdio>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>

namespace ema::tools::emactl {

bool decode_capture(const std::string& path, std::ostream& out, std::ostream& err) {
  std::ifstream in(path);
  if (!in) {
    err << "emactl decode: " << path << ": cannot read\n";
    return false;
  }
  const std::vector<std::string> names = drivers::can::all_signal_names();
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < names.size(); ++i) column[names[i]] = i;
  out << "t_s,interface,id,message,error";
  for (const auto& n : names) out << "," << n;
  out << "\n";
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    // "(1700000000.123456) vcan0 201#..." : the time and the interface are the line's first two fields.
    std::istringstream fields(line);
    std::string stamp, iface;
    fields >> stamp >> iface;
    if (stamp.size() > 2 && stamp.front() == '(' && stamp.back() == ')') stamp = stamp.substr(1, stamp.size() - 2);
    const auto f = drivers::can::parse_candump(line);
    std::vector<std::string> cells(names.size());
    std::string message, error, id;
    if (!f) {
      error = "not a standard candump frame";
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "%03X", static_cast<unsigned>(f->id));
      id = buf;
      const drivers::can::FrameSignals s = drivers::can::frame_signals(*f);
      message = s.message;
      error = s.error;
      for (const auto& [name, value] : s.signals) cells[column.at(name)] = firmware::number_text(value);
    }
    out << stamp << "," << iface << "," << id << "," << message << "," << error;
    for (const auto& c : cells) out << "," << c;
    out << "\n";
  }
  return true;
}

}  // namespace ema::tools::emactl
