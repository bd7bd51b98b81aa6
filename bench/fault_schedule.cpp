#include "bench/fault_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace ema::bench {
namespace {

constexpr const char* kKinds =
    "rx-corrupt, tx-corrupt, heartbeat-stop NODE, over-temperature NODE, pre-operational NODE, position-nan, "
    "position-offset DX, position-stop";

void sort_spans(FaultWindows& w) {
  std::sort(w.begin(), w.end(), [](const FaultWindow& a, const FaultWindow& b) { return a.from_ns < b.from_ns; });
}

class LineReader {
 public:
  LineReader(const std::string& path, int line, std::vector<std::string> fields)
      : where_(path + ":" + std::to_string(line) + ": "), fields_(std::move(fields)) {}

  [[noreturn]] void refuse(const std::string& what) const { throw std::runtime_error(where_ + what); }

  /// Field k as a number in [lo, hi]; name says what it is in the message.
  double number(std::size_t k, const char* name, double lo, double hi, bool nonzero = false, bool whole = false) const {
    if (k >= fields_.size()) refuse(std::string("missing ") + name + " (" + form() + ")");
    const std::string& v = fields_[k];
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    const bool good = end != v.c_str() && *end == '\0' && x >= lo && x <= hi && !(nonzero && x == 0.0) &&
                      !(whole && x != std::floor(x));
    if (!good) {
      std::ostringstream m;
      m << name << " " << v << ": expected " << (whole ? "a whole number" : "a number") << " in [" << lo << ", "
        << hi << "]" << (nonzero ? ", not 0" : "");
      refuse(m.str());
    }
    return x;
  }
  void expect_fields(std::size_t n) const {
    if (fields_.size() > n) refuse("'" + fields_[n] + "' after the fault (" + form() + ")");
  }
  const std::string& kind() const { return fields_[2]; }

 private:
  std::string form() const { return "T D " + (fields_.size() > 2 ? fields_[2] : std::string("KIND")) + " ..."; }
  std::string where_;
  std::vector<std::string> fields_;
};

}  // namespace

void merge_into(NodeFaults& a, const NodeFaults& b) {
  for (auto [to, from] : {std::pair{&a.heartbeat_stop, &b.heartbeat_stop},
                          std::pair{&a.over_temperature, &b.over_temperature},
                          std::pair{&a.pre_operational, &b.pre_operational}}) {
    to->insert(to->end(), from->begin(), from->end());
    sort_spans(*to);
  }
}

FaultSchedule load_fault_schedule(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  FaultSchedule s;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    text = text.substr(0, text.find('#'));
    std::istringstream words(text);
    std::vector<std::string> f;
    for (std::string w; words >> w;) f.push_back(w);
    if (f.empty()) continue;
    const LineReader r(path, line, f);
    if (f.size() < 3) r.refuse("expected T D KIND, KIND one of " + std::string(kKinds));
    const double t_s = r.number(0, "T", 0.0, 1e6);
    const double d_s = r.number(1, "D", 0.0, 1e6, true);
    FaultWindow w{bench_ns(t_s), bench_ns(t_s) + bench_ns(d_s)};
    const std::string& kind = r.kind();
    FaultWindows* plain = kind == "rx-corrupt"      ? &s.rx_corrupt
                          : kind == "tx-corrupt"    ? &s.tx_corrupt
                          : kind == "position-nan"  ? &s.position_nan
                          : kind == "position-stop" ? &s.position_stop
                                                    : nullptr;
    if (plain) {
      r.expect_fields(3);
      plain->push_back(w);
    } else if (kind == "position-offset") {
      w.value = r.number(3, "DX", -10.0, 10.0, true);
      r.expect_fields(4);
      s.position_offset.push_back(w);
    } else if (kind == "heartbeat-stop" || kind == "over-temperature" || kind == "pre-operational") {
      const int node = static_cast<int>(r.number(3, "NODE", 1, 127, false, true));
      r.expect_fields(4);
      NodeFaults& n = s.nodes[node];
      (kind == "heartbeat-stop" ? n.heartbeat_stop : kind == "over-temperature" ? n.over_temperature
                                                                                : n.pre_operational)
          .push_back(w);
    } else {
      r.refuse("unknown fault '" + kind + "', expected one of " + kKinds);
    }
    ++s.faults;
  }
  for (FaultWindows* w : {&s.rx_corrupt, &s.tx_corrupt, &s.position_nan, &s.position_offset, &s.position_stop})
    sort_spans(*w);
  for (auto& [node, n] : s.nodes) merge_into(n, NodeFaults{});
  return s;
}

}  // namespace ema::bench
