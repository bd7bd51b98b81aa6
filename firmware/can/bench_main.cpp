// ema-bench-sim: the emulated bench on a real CAN interface. Coil driver nodes (sim_hal/bench/driver_node),
// the field stage (the true actuation matrix), the microrobot plant in flowing blood (sim_hal/sim_plant)
// and the tracking computer sending position datagrams over UDP (drivers/udp/), all from the same
// scenario TOML as the controller. Fault injection by option (see usage()).
//
// Time: t = CLOCK_MONOTONIC - start of this process; datagram timestamps are absolute CLOCK_MONOTONIC,
// the controller on the same host subtracts its own epoch (docs/position-datagram.md).
#include "drivers/can/protocol.hpp"
#include "drivers/can/socketcan.hpp"
#include "drivers/udp/udp_position_sender.hpp"
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/config.hpp"
#include "firmware/sim_session.hpp"
#include "sim_hal/bench/driver_node.hpp"
#include "sim_hal/bench/frame_faults.hpp"
#include "sim_hal/bench/tracker_faults.hpp"
#include "sim_hal/sim_plant.hpp"
#include "sim_hal/sim_position_sensor.hpp"

#include <poll.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace ema;
using drivers::can::Frame;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int64_t kTickNs = 1'000'000;  // [ns] node/plant/tracker tick (watchdog resolution)
constexpr std::int64_t kStallNs = 5'000'000;  // [ns] a tick this late: the bench process itself stalled

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

void usage(std::FILE* out) {
  std::fputs(
      "usage: ema-bench-sim --scenario FILE [options]\n"
      "\n"
      "  --scenario FILE        scenario TOML ([sim] plant/flow/sensor, [coils] actuation, [can] nodes)\n"
      "  --interface NAME       CAN interface (default [can] interface)\n"
      "  --udp HOST:PORT        where position datagrams go (default 127.0.0.1:[can] position_port)\n"
      "  --duration S           run time; 0 = until SIGINT/SIGTERM (default [sim] duration_s)\n"
      "  --truth FILE.csv       log the truth every tick: t_mono_ns, t_s, y, v, flow per axis, coil currents\n"
      "  --seed N               seed of the frame faults (the sensor noise uses [sim.sensor] seed)\n"
      "  --quiet                print only the counters at exit\n"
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
      "  --position-freeze T    tracker repeats the last position (fresh timestamps) from T\n"
      "  --position-stop T      tracker stops sending from T (stale stream)\n"
      "  --position-offset T:DX from T every datagram's position on axis 0 is shifted by DX metres\n"
      "  --position-nan T       from T every datagram carries NaN positions (CRC and sequence still valid)\n"
      "times T are seconds after the bench started; D > 0 seconds\n",
      out);
}

struct Options {
  std::string scenario;
  std::optional<std::string> interface_name, truth;
  std::string udp_host = "127.0.0.1";
  int udp_port = -1;
  std::optional<double> duration_s;
  sim::bench::FrameFaultConfig rx, tx;
  double delay_ms = 2.0;
  std::uint64_t seed = 1;
  int hb_stop_node = -1;
  double hb_stop_at_s = kInf;
  int overtemp_node = -1;
  double overtemp_at_s = kInf;
  int preop_node = -1;
  double preop_at_s = kInf;
  double bus_off_at_s = kInf, bus_off_for_s = 0.0;
  double burst_at_s = kInf, burst_for_s = 0.0;
  std::optional<double> freeze_at_s, stop_at_s;
  double offset_at_s = kInf, offset_m = 0.0;
  double nan_at_s = kInf;
  bool quiet = false;
};

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "ema-bench-sim: %s\n", what.c_str());
  usage(stderr);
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

Options parse(int argc, char** argv) {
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
    } else if (a == "--duration") o.duration_s = parse_number(a, value(), 0, 1e6);
    else if (a == "--truth") o.truth = value();
    else if (a == "--seed") o.seed = static_cast<std::uint64_t>(parse_number(a, value(), 0, 1e15));
    else if (a == "--quiet") o.quiet = true;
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
    else if (a == "--tx-corrupt-burst")
      parse_pair(a, value(), "T:D (T seconds >= 0, D seconds > 0)", kTime, o.burst_at_s, kDuration, o.burst_for_s);
    else if (a == "--position-freeze") o.freeze_at_s = parse_time(a, value());
    else if (a == "--position-stop") o.stop_at_s = parse_time(a, value());
    else if (a == "--position-offset")
      parse_pair(a, value(), "T:DX (T seconds >= 0, DX metres, non-zero, -10 <= DX <= 10)", kTime, o.offset_at_s,
                 kShift, o.offset_m);
    else if (a == "--position-nan") o.nan_at_s = parse_time(a, value());
    else if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    } else usage_error("unknown argument '" + a + "'");
  }
  if (o.scenario.empty()) usage_error("give --scenario FILE");
  return o;
}

std::vector<sim::bench::DriverNode> make_nodes(const firmware::ControllerConfig& cfg, const Options& o) {
  const drivers::can::CanLinkConfig& l = cfg.can.link;
  std::vector<sim::bench::DriverNode> nodes;
  for (const std::uint8_t id : l.node_ids) {
    sim::bench::NodeConfig nc;
    nc.node_id = id;
    nc.fd = l.fd;
    nc.current_scale_a_per_count = l.current_scale_a_per_count;
    nc.cycle_ns = static_cast<std::int64_t>(std::llround(1e9 / l.loop_rate_hz));
    nc.watchdog_cycles = l.watchdog_cycles;
    nc.heartbeat_period_ns = static_cast<std::int64_t>(l.heartbeat_period_s * 1e9);
    nc.status_period_ns = static_cast<std::int64_t>(l.status_period_s * 1e9);
    nc.controller_node_id = l.controller_node_id;
    nc.controller_heartbeat_timeout_ns = static_cast<std::int64_t>(3.0 * l.controller_heartbeat_period_s * 1e9);
    nc.temperature_c = cfg.can.bench.temperature_c;
    nc.supply_v = cfg.can.bench.supply_v;
    for (std::size_t i = 0; i < l.coils.size(); ++i) {
      if (l.coils[i].node_id != id) continue;
      nc.channels.push_back({l.coils[i].channel, static_cast<int>(i), cfg.can.bench.inductance_h[i],
                             cfg.can.bench.resistance_ohm[i], cfg.current_limit_a[static_cast<int>(i)]});
    }
    sim::bench::NodeFaults nf;
    if (o.hb_stop_node == id) nf.heartbeat_stop_at_s = o.hb_stop_at_s;
    if (o.overtemp_node == id) nf.over_temperature_at_s = o.overtemp_at_s;
    if (o.preop_node == id) nf.pre_operational_at_s = o.preop_at_s;
    nodes.emplace_back(nc, nf);
  }
  return nodes;
}

void print_counters(const std::vector<sim::bench::DriverNode>& nodes, const sim::bench::FrameFaultInjector& rx,
                    const sim::bench::FrameFaultInjector& tx, const sim::bench::TrackerFaultInjector& tracker,
                    const drivers::udp::UdpPositionSender& udp, std::uint64_t bus_off_dropped) {
  std::uint64_t rejected = 0;
  for (const auto& n : nodes) {
    const auto& c = n.counters();
    rejected += c.e2e_wrong_crc + c.e2e_repeated + c.e2e_wrong_sequence;
    std::printf("bench node %u: state 0x%02x latched %d flags 0x%04x setpoint_frames %llu e2e_ok %llu "
                "wrong_crc %llu repeated %llu wrong_sequence %llu malformed %llu syncs %llu applied %llu skipped %llu "
                "limited %llu watchdog_expiries %llu emergencies %llu\n",
                n.config().node_id, static_cast<unsigned>(n.state()), n.latched() ? 1 : 0, n.error_flags(),
                static_cast<unsigned long long>(c.setpoint_frames), static_cast<unsigned long long>(c.e2e_ok),
                static_cast<unsigned long long>(c.e2e_wrong_crc), static_cast<unsigned long long>(c.e2e_repeated),
                static_cast<unsigned long long>(c.e2e_wrong_sequence), static_cast<unsigned long long>(c.wrong_length),
                static_cast<unsigned long long>(c.syncs),
                static_cast<unsigned long long>(c.syncs_applied), static_cast<unsigned long long>(c.syncs_skipped),
                static_cast<unsigned long long>(c.currents_limited),
                static_cast<unsigned long long>(c.watchdog_expiries), static_cast<unsigned long long>(c.emergencies));
  }
  auto faults = [](const char* side, const sim::bench::FrameFaultCounters& c) {
    std::printf("bench faults %s: frames %llu dropped %llu repeated %llu corrupted %llu delayed %llu\n", side,
                static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.dropped),
                static_cast<unsigned long long>(c.repeated), static_cast<unsigned long long>(c.corrupted),
                static_cast<unsigned long long>(c.delayed));
  };
  faults("rx", rx.counters());
  faults("tx", tx.counters());
  std::printf("bench tx corrupt burst: %llu frames\n",
              static_cast<unsigned long long>(tx.counters().burst_corrupted));
  std::printf("bench bus-off frames dropped %llu\n", static_cast<unsigned long long>(bus_off_dropped));
  std::printf("bench tracker: sent %llu errors %llu\n", static_cast<unsigned long long>(udp.counters().sent),
              static_cast<unsigned long long>(udp.counters().errors));
  std::printf("bench tracker faults: offset %llu nan %llu\n",
              static_cast<unsigned long long>(tracker.counters().offset),
              static_cast<unsigned long long>(tracker.counters().nan));
  std::printf("bench e2e_rejected %llu\n", static_cast<unsigned long long>(rejected));
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  firmware::ControllerConfig cfg;
  try {
    cfg = firmware::load_config(o.scenario);
  } catch (const firmware::ConfigError& e) {
    std::fprintf(stderr, "ema-bench-sim: configuration refused: %s\n", e.what());
    return 3;
  }
  if (!cfg.can.present || !cfg.has_sim) {
    std::fprintf(stderr, "ema-bench-sim: %s needs a [can] and a [sim] section\n", o.scenario.c_str());
    return 3;
  }

  drivers::can::CanSocketOptions so;
  so.interface_name = o.interface_name.value_or(cfg.can.link.interface_name);
  so.fd = cfg.can.link.fd;
  auto sr = drivers::can::CanSocket::open(so);
  if (!sr.socket) {
    std::fprintf(stderr, "ema-bench-sim: %s\n", sr.error.c_str());
    return 1;
  }
  drivers::can::CanSocket& sock = *sr.socket;
  auto ur = drivers::udp::UdpPositionSender::create(
      o.udp_host, static_cast<std::uint16_t>(o.udp_port > 0 ? o.udp_port : cfg.can.position_port));
  if (!ur.sender) {
    std::fprintf(stderr, "ema-bench-sim: %s\n", ur.error.c_str());
    return 1;
  }
  drivers::udp::UdpPositionSender& udp = *ur.sender;

  std::FILE* truth = nullptr;
  if (o.truth) {
    truth = std::fopen(o.truth->c_str(), "w");
    if (!truth) {
      std::fprintf(stderr, "ema-bench-sim: cannot write %s\n", o.truth->c_str());
      return 1;
    }
    std::fprintf(truth, "t_mono_ns,t_s");
    for (int k = 0; k < cfg.axes; ++k) std::fprintf(truth, ",y%d_m,v%d_mps,vf%d_mps", k, k, k);
    for (int j = 0; j < cfg.actuation.cols(); ++j) std::fprintf(truth, ",i%d_a", j);
    std::fprintf(truth, "\n");
  }

  // The physics: currents come from the nodes' own L/R dynamics, so the plant's coil model is ideal.
  sim::SimPlantConfig pc = firmware::plant_config(cfg);
  pc.coil_time_constant_s = 0.0;
  sim::SimPlant plant(pc);
  sim::SimSensorConfig sc = cfg.sim.sensor;
  if (o.freeze_at_s) sc.freeze_after_s = *o.freeze_at_s;
  if (o.stop_at_s) sc.stop_after_s = *o.stop_at_s;
  sim::SimPositionSensor tracker(sc);

  sim::bench::FrameFaultConfig rxc = o.rx, txc = o.tx;
  rxc.delay_ns = txc.delay_ns = static_cast<std::int64_t>(o.delay_ms * 1e6);
  rxc.seed = o.seed;
  txc.seed = o.seed + 1;
  if (o.burst_at_s < kInf) {
    txc.burst_from_ns = static_cast<std::int64_t>(o.burst_at_s * 1e9);
    txc.burst_to_ns = txc.burst_from_ns + static_cast<std::int64_t>(o.burst_for_s * 1e9);
  }
  sim::bench::FrameFaultInjector rx_faults(rxc), tx_faults(txc);
  sim::bench::TrackerFaultConfig tfc;
  if (o.offset_at_s < kInf) {
    tfc.offset_from_ns = static_cast<std::int64_t>(o.offset_at_s * 1e9);
    tfc.offset_m = o.offset_m;
  }
  if (o.nan_at_s < kInf) tfc.nan_from_ns = static_cast<std::int64_t>(o.nan_at_s * 1e9);
  sim::bench::TrackerFaultInjector tracker_faults(tfc);
  std::vector<sim::bench::DriverNode> nodes = make_nodes(cfg, o);
  const int coils = static_cast<int>(cfg.actuation.cols());

  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);

  const std::int64_t epoch_ns = firmware::rt::monotonic_now_ns();
  // The same instant on CLOCK_REALTIME, so a candump capture joins the bench's time (its truth, its stalls).
  const std::int64_t epoch_realtime_ns = firmware::rt::realtime_at_ns(epoch_ns);
  const double duration_s = o.duration_s.value_or(cfg.sim.duration_s);
  const std::int64_t end_ns = duration_s > 0 ? static_cast<std::int64_t>(duration_s * 1e9) : -1;
  const auto bus_off_from = static_cast<std::int64_t>(std::min(o.bus_off_at_s, 1e6) * 1e9);
  const auto bus_off_to = bus_off_from + static_cast<std::int64_t>(o.bus_off_for_s * 1e9);
  std::uint64_t bus_off_dropped = 0;
  if (!o.quiet)
    std::printf("ema-bench-sim: %zu nodes, %d coils on %s, datagrams to %s:%d, epoch %lld ns CLOCK_MONOTONIC, "
                "%lld ns CLOCK_REALTIME\n",
                nodes.size(), coils, so.interface_name.c_str(), o.udp_host.c_str(),
                o.udp_port > 0 ? o.udp_port : cfg.can.position_port, static_cast<long long>(epoch_ns),
                static_cast<long long>(epoch_realtime_ns));
  std::fflush(stdout);

  std::vector<Frame> incoming, outgoing;
  auto send_all = [&](std::int64_t t) {
    const bool off = t >= bus_off_from && t < bus_off_to;
    for (auto& n : nodes)
      for (const Frame& f : n.take_outbox()) tx_faults.pass(f, t, outgoing);
    tx_faults.due(t, outgoing);
    for (const Frame& f : outgoing) {
      if (off) ++bus_off_dropped;
      else sock.send(f);  // a full queue drops the frame (counted by the socket); the bench never waits
    }
    outgoing.clear();
  };
  for (auto& n : nodes) n.power_on(0);
  send_all(0);

  control::CoilVector currents = control::CoilVector::Zero(coils);
  std::int64_t next_tick = 0, next_frame = 0, last_tick = 0, stalled_ns = 0;
  std::uint64_t stalls = 0;
  const std::int64_t frame_ns = tracker.period_ns();
  drivers::can::Received in;
  while (!g_stop.load()) {
    std::int64_t t = firmware::rt::monotonic_now_ns() - epoch_ns;
    if (end_ns >= 0 && t >= end_ns) break;
    if (t < next_tick) {
      const std::int64_t wait = next_tick - t;
      pollfd p{sock.native_handle(), POLLIN, 0};
      const timespec ts{0, static_cast<long>(wait)};
      ppoll(&p, 1, &ts, nullptr);
      t = firmware::rt::monotonic_now_ns() - epoch_ns;
    }
    const bool off = t >= bus_off_from && t < bus_off_to;
    for (;;) {
      const drivers::can::RecvStatus rs = sock.receive(in);
      if (rs == drivers::can::RecvStatus::kEmpty || rs == drivers::can::RecvStatus::kInterfaceDown ||
          rs == drivers::can::RecvStatus::kError)
        break;
      if (rs != drivers::can::RecvStatus::kFrame) continue;
      if (off) {
        ++bus_off_dropped;
        continue;
      }
      rx_faults.pass(in.frame, t, incoming);
    }
    rx_faults.due(t, incoming);
    for (const Frame& f : incoming)
      for (auto& n : nodes) n.on_frame(f, t);
    incoming.clear();
    if (t < next_tick) continue;
    next_tick += kTickNs;
    if (next_tick <= t) next_tick = t + kTickNs;  // after a stall: no burst of catch-up ticks
    // A tick far later than asked means this process was not running; frames that arrived meanwhile
    // were queued and are processed above, so only the emulator's own stall is forgiven.
    const std::int64_t late_ns = t - last_tick - kTickNs;
    if (last_tick > 0 && late_ns > kStallNs) {
      ++stalls;
      stalled_ns += late_ns;
      for (auto& n : nodes) n.forgive(late_ns, t);
    }
    last_tick = t;

    // The tracker images the robot at its own frame instants.
    while (next_frame <= t) {
      plant.advance_to(next_frame);
      tracker.capture(next_frame, plant.position_m());
      next_frame += frame_ns;
    }
    plant.advance_to(t);
    for (auto& n : nodes) {
      n.tick(t);
      for (std::size_t k = 0; k < n.config().channels.size(); ++k)
        currents[n.config().channels[k].coil_index] = n.current_a(k);
    }
    plant.set_current_setpoints(currents);
    tracker.set_now(t);
    if (const auto m = tracker.poll()) {
      drivers::udp::PositionDatagram d;
      d.axes = static_cast<std::uint8_t>(cfg.axes);
      d.sequence = m->sequence;
      d.timestamp_ns = epoch_ns + m->timestamp_ns;
      for (int k = 0; k < cfg.axes; ++k) d.position_m[static_cast<std::size_t>(k)] = m->position_m[k];
      d.quality = static_cast<float>(m->quality);
      tracker_faults.apply(t, d);
      udp.send(d);
    }
    send_all(t);
    if (truth) {
      const control::AxisVector y = plant.position_m(), v = plant.velocity_mps(), vf = plant.flow_mps();
      std::fprintf(truth, "%lld,%.6f", static_cast<long long>(epoch_ns + t), control::to_seconds(t));
      for (int k = 0; k < cfg.axes; ++k) std::fprintf(truth, ",%.9g,%.9g,%.9g", y[k], v[k], vf[k]);
      for (int j = 0; j < coils; ++j) std::fprintf(truth, ",%.6g", currents[j]);
      std::fprintf(truth, "\n");
    }
  }
  if (truth && std::fclose(truth) != 0) {
    std::fprintf(stderr, "ema-bench-sim: writing %s failed\n", o.truth->c_str());
    return 1;
  }
  print_counters(nodes, rx_faults, tx_faults, tracker_faults, udp, bus_off_dropped);
  std::printf("bench stalls %llu, %.3f s in total (forgiven to the watchdogs)\n",
              static_cast<unsigned long long>(stalls), static_cast<double>(stalled_ns) * 1e-9);
  return 0;
}
