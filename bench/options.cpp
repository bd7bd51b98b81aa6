#include "bench/options.hpp"

#include "bench/bench_settings.hpp"
#include "bench/truth_settings.hpp"
#include "firmware/config/settings_text.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace ema::bench {

void print_usage(std::FILE* out) {
  std::fputs(
      "usage: ema-bench-sim --scenario FILE [options]\n"
      "\n"
      "  --scenario FILE        scenario TOML ([sim] plant/flow/sensor, [coils] actuation, [can] nodes)\n"
      "  --interface NAME       CAN interface (default [can] interface)\n"
      "  --udp HOST:PORT        where position datagrams go (default 127.0.0.1:[can] position_port)\n"
      "  --position-key-file FILE  sign the datagrams (version 2) with the 32-byte key in FILE, as the\n"
      "                         controller's [can] position_key_file (mode 0600 or 0400)\n"
      "  --igtl server:PORT | client:HOST:PORT\n"
      "                         publish the tracker as OpenIGTLink TRANSFORM (device \"Tracker\", mm, header\n"
      "                         timestamp on CLOCK_MONOTONIC) instead of datagrams, listening or connecting\n"
      "  --duration S           run time; 0 = until SIGINT/SIGTERM (default [sim] duration_s)\n"
      "  --truth FILE.csv       log the truth every tick: t_mono_ns, t_s, y, v, flow per axis, coil currents,\n"
      "                         the tracker clock's reading t_tracker_ns\n"
      "  --bench-truth FILE     the bench as it really is: crossed, inverted or dead channels, missing or\n"
      "                         duplicated nodes, true actuation matrix, bandwidths, heating, still phantom\n"
      "  --seed N               seed of the frame faults (the sensor noise uses [sim.sensor] seed)\n"
      "  --quiet                print only the counters at exit\n"
      "  --arbitration          the nodes receive frames as a bus of [can] bitrate_bps would deliver them:\n"
      "                         the controller's frames in its order, each after its bit time, against a\n"
      "                         babbler (--babble) that wins over higher identifiers (vcan has neither)\n"
      "  --settings-table       print the [bench] settings table as Markdown and exit\n"
      "  --truth-settings-table print the bench truth file's [truth] settings table as Markdown and exit\n"
      "fault injection (shares are 0..1 of the end-to-end protected frames):\n"
      "  --rx-drop|--rx-repeat|--rx-corrupt|--rx-delay SHARE   setpoint frames as the nodes receive them\n"
      "  --tx-drop|--tx-repeat|--tx-corrupt|--tx-delay SHARE   heartbeat/status/EMCY frames the nodes send\n"
      "  --delay-ms MS          hold-back of delayed frames (default 2)\n"
      "  --heartbeat-stop NODE:T      node NODE stops its heartbeat at T seconds\n"
      "  --over-temperature NODE:T    node NODE reports over-temperature (EMCY 0x4210) at T\n"
      "  --pre-operational NODE:T     node NODE, once operational from T, drops to pre-operational unasked\n"
      "                               (outputs off, heartbeat 0x7F, no EMCY)\n"
      "  --tx-corrupt-burst T:D from T for D seconds every heartbeat/status/EMCY frame the nodes send has\n"
      "                         its E2E CRC inverted\n"
      "  --bus-off T:D          from T for D seconds the bench neither sends nor receives (vcan cannot go\n"
      "                         bus-off; this is what the controller sees of a bench whose bus is off)\n"
      "  --babble T:D           from T for D seconds a babbling node keeps the bus busy with 8-byte frames on\n"
      "                         0x001, which win every arbitration: the nodes receive nothing else, the\n"
      "                         frames go out on the interface at the bus's pace (implies --arbitration)\n"
      "  --position-freeze T    tracker repeats the last position (fresh timestamps) from T\n"
      "  --position-stop T      tracker stops sending from T (stale stream)\n"
      "  --position-offset T:DX from T every datagram's position on axis 0 is shifted by DX metres\n"
      "  --position-nan T       from T every datagram carries NaN positions (CRC and sequence still valid)\n"
      "  --tracker-clock OFFSET_S:DRIFT_PPM[:STEP_AT_S:STEP_S]\n"
      "                         stamp the datagrams on a tracking computer's own clock: OFFSET_S seconds off\n"
      "                         CLOCK_MONOTONIC at the bench's start (-1e6..1e6), DRIFT_PPM faster (-100..100),\n"
      "                         set by STEP_S seconds (non-zero, -10..10) at bench time STEP_AT_S; the\n"
      "                         controller then needs [can] position_clock = \"estimated\"\n"
      "  --igtl-restart T:D     the OpenIGTLink tracker stops at T (its sockets closed) and starts again D later\n"
      "  --schedule FILE        many faults, each in its span: lines 'T D KIND [ARG]', KIND rx-corrupt,\n"
      "                         tx-corrupt, heartbeat-stop NODE, over-temperature NODE, pre-operational NODE,\n"
      "                         position-nan, position-offset DX, position-stop (bench/fault_schedule.hpp)\n"
      "times T are seconds after the bench started; D > 0 seconds\n",
      out);
}
namespace {

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "ema-bench-sim: %s\n", what.c_str());
  print_usage(stderr);
  std::exit(2);
}

std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

/// What a number given on the command line may be.
struct Allowed {
  double lo, hi;
  bool nonzero = false;  ///< 0 would inject nothing
  bool whole = false;
};
constexpr Allowed kTime{0, 1e6};                 // [s] after the bench started
constexpr Allowed kDuration{0, 1e6, true};       // [s]
constexpr Allowed kNode{1, 127, false, true};    // CANopen node ID
constexpr Allowed kShift{-10, 10, true};         // [m] beyond any workspace box the configuration accepts

std::optional<double> to_number(const std::string& v, const Allowed& r) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end == v.c_str() || *end != '\0' || !(x >= r.lo && x <= r.hi)) return std::nullopt;
  if ((r.nonzero && x == 0.0) || (r.whole && x != std::floor(x))) return std::nullopt;
  return x;
}

double parse_number(const std::string& opt, const std::string& v, double lo, double hi) {
  const auto x = to_number(v, Allowed{lo, hi});
  if (!x) usage_error(opt + " " + v + ": expected a number in [" + number_text(lo) + ", " + number_text(hi) + "]");
  return *x;
}

double parse_time(const std::string& opt, const std::string& v) {
  const auto x = to_number(v, kTime);
  if (!x) usage_error(opt + " " + v + ": expected T (seconds after the bench started, 0..1e6)");
  return *x;
}

/// A:B, each part within its Allowed; form names the parts in the error message.
void parse_pair(const std::string& opt, const std::string& v, const char* form, const Allowed& ra, double& a,
                const Allowed& rb, double& b) {
  const auto colon = v.find(':');
  const auto x = colon == std::string::npos ? std::nullopt : to_number(v.substr(0, colon), ra);
  const auto y = colon == std::string::npos ? std::nullopt : to_number(v.substr(colon + 1), rb);
  if (!x || !y) usage_error(opt + " " + v + ": expected " + form);
  a = *x;
  b = *y;
}

}  // namespace

std::optional<TrackerClock> parse_tracker_clock(const std::string& value, std::string& error) {
  constexpr const char* kForm = "expected OFFSET_S:DRIFT_PPM[:STEP_AT_S:STEP_S]";
  std::vector<std::string> parts;
  for (std::size_t from = 0;;) {
    const auto colon = value.find(':', from);
    parts.push_back(value.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
    if (colon == std::string::npos) break;
    from = colon + 1;
  }
  if (parts.size() != 2 && parts.size() != 4) {
    error = std::string(kForm) + " (2 or 4 fields, " + std::to_string(parts.size()) + " given)";
    return std::nullopt;
  }
  struct Field {
    const char* name;
    Allowed allowed;
    const char* range;
  };
  const Field fields[] = {
      {"OFFSET_S", Allowed{-1e6, 1e6}, "seconds in [-1e+06, 1e+06]"},
      {"DRIFT_PPM", Allowed{-TrackerClock::kMaxDriftPpm, TrackerClock::kMaxDriftPpm},
       "ppm in [-100, 100], what the controller's clock estimate fits"},
      {"STEP_AT_S", kTime, "seconds after the bench started, in [0, 1e+06]"},
      {"STEP_S", Allowed{-10, 10, true}, "seconds in [-10, 10], non-zero"},
  };
  double x[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto v = to_number(parts[i], fields[i].allowed);
    if (!v) {
      error = std::string(kForm) + ": " + fields[i].name + " '" + parts[i] + "' is not " + fields[i].range;
      return std::nullopt;
    }
    x[i] = *v;
  }
  TrackerClock c;
  c.offset_s = x[0];
  c.drift_ppm = x[1];
  if (parts.size() == 4) {
    c.step_at_s = x[2];
    c.step_s = x[3];
  }
  return c;
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    auto share = [&]() { return parse_number(a, value(), 0.0, 1.0); };
    // NODE:T options: a fault of node NODE from T seconds.
    auto node_at = [&](int& node, double& at_s) {
      double n = 0;
      parse_pair(a, value(), "NODE:T (NODE 1..127, T seconds >= 0)", kNode, n, kTime, at_s);
      node = static_cast<int>(n);
    };
    if (a == "--scenario") o.scenario = value();
    else if (a == "--interface") o.interface_name = value();
    else if (a == "--udp") {
      const std::string v = value();
      const auto colon = v.rfind(':');
      if (colon == std::string::npos) usage_error("--udp " + v + ": expected HOST:PORT");
      o.udp_host = v.substr(0, colon);
      o.udp_port = static_cast<int>(parse_number(a, v.substr(colon + 1), 1, 65535));
    } else if (a == "--position-key-file") o.position_key_file = value();
    else if (a == "--duration") o.duration_s = parse_number(a, value(), 0, 1e6);
    else if (a == "--truth") o.truth = value();
    else if (a == "--bench-truth") o.bench_truth = value();
    else if (a == "--seed") o.seed = static_cast<std::uint64_t>(parse_number(a, value(), 0, 1e15));
    else if (a == "--quiet") o.quiet = true;
    else if (a == "--arbitration") o.arbitration = true;
    else if (a == "--rx-drop") o.rx.drop_share = share();
    else if (a == "--rx-repeat") o.rx.repeat_share = share();
    else if (a == "--rx-corrupt") o.rx.corrupt_share = share();
    else if (a == "--rx-delay") o.rx.delay_share = share();
    else if (a == "--tx-drop") o.tx.drop_share = share();
    else if (a == "--tx-repeat") o.tx.repeat_share = share();
    else if (a == "--tx-corrupt") o.tx.corrupt_share = share();
    else if (a == "--tx-delay") o.tx.delay_share = share();
    else if (a == "--delay-ms") o.delay_ms = parse_number(a, value(), 0, 1000);
    else if (a == "--heartbeat-stop") node_at(o.hb_stop_node, o.hb_stop_at_s);
    else if (a == "--over-temperature") node_at(o.overtemp_node, o.overtemp_at_s);
    else if (a == "--pre-operational") node_at(o.preop_node, o.preop_at_s);
    else if (a == "--bus-off")
      parse_pair(a, value(), "T:D (T seconds >= 0, D seconds > 0)", kTime, o.bus_off_at_s, kDuration, o.bus_off_for_s);
    else if (a == "--babble") {
      parse_pair(a, value(), "T:D (T seconds >= 0, D seconds > 0)", kTime, o.babble_at_s, kDuration, o.babble_for_s);
      o.arbitration = true;
    } else if (a == "--tx-corrupt-burst")
      parse_pair(a, value(), "T:D (T seconds >= 0, D seconds > 0)", kTime, o.burst_at_s, kDuration, o.burst_for_s);
    else if (a == "--position-freeze") o.freeze_at_s = parse_time(a, value());
    else if (a == "--position-stop") o.stop_at_s = parse_time(a, value());
    else if (a == "--position-offset")
      parse_pair(a, value(), "T:DX (T seconds >= 0, DX metres, non-zero, -10 <= DX <= 10)", kTime, o.offset_at_s,
                 kShift, o.offset_m);
    else if (a == "--position-nan") o.nan_at_s = parse_time(a, value());
    else if (a == "--tracker-clock") {
      const std::string v = value();
      std::string error;
      const auto c = parse_tracker_clock(v, error);
      if (!c) usage_error(a + " " + v + ": " + error);
      o.tracker_clock = *c;
    }
    else if (a == "--igtl") {
      const std::string v = value();
      if (v.rfind("server:", 0) != 0 && v.rfind("client:", 0) != 0)
        usage_error("--igtl " + v + ": expected server:PORT or client:HOST:PORT");
      const auto colon = v.rfind(':');
      parse_number(a, v.substr(colon + 1), 1, 65535);
      if (v.rfind("client:", 0) == 0 && colon <= 7) usage_error("--igtl " + v + ": expected client:HOST:PORT");
#ifndef EMA_HAVE_IGTL
      usage_error("--igtl: this build has no OpenIGTLink (a cross build: Debian's libopenigtlink-dev is for the host only)");
#endif
      o.igtl = v;
    } else if (a == "--igtl-restart") {
      const std::string v = value();
      const auto colon = v.find(':');
      if (colon == std::string::npos) usage_error("--igtl-restart " + v + ": expected T:D");
      o.igtl_restart_at_s = parse_time(a, v.substr(0, colon));
      o.igtl_restart_for_s = parse_number(a, v.substr(colon + 1), 1e-3, 1e6);
    }
    else if (a == "--schedule") {
      try {
        o.schedule = load_fault_schedule(value());
      } catch (const std::runtime_error& e) {
        usage_error(std::string("--schedule ") + e.what());
      }
    } else if (a == "--settings-table") {
      // The [bench] settings as Markdown (the README's key table).
      std::fputs(firmware::settings_markdown(settings::kBenchSettings).c_str(), stdout);
      std::exit(0);
    } else if (a == "--truth-settings-table") {
      std::fputs(firmware::settings_markdown(settings::kTruthSettings).c_str(), stdout);
      std::exit(0);
    } else if (a == "--help" || a == "-h") {
      print_usage(stdout);
      std::exit(0);
    } else usage_error("unknown argument '" + a + "'");
  }
  if (o.scenario.empty()) usage_error("give --scenario FILE");
  return o;
}

}  // namespace ema::bench
