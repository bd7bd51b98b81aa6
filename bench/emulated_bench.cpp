#include "bench/emulated_bench.hpp"

#include "bench/bench_truth.hpp"
#include "drivers/udp/position_key_file.hpp"

#include "firmware/rt/monotonic_clock.hpp"
#include "firmware/sim/sim_session.hpp"

#include <poll.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace ema::bench {
namespace {

using drivers::can::Frame;

// --babble: the babbling node's identifier (the highest priority after NMT's 0x000) and the first bytes
// of its payload, which tell its frames from anyone else's on 0x001.
constexpr std::uint32_t kBabbleId = 0x001;
constexpr std::array<std::uint8_t, 4> kBabbleMark{0xBA, 0xBB, 0x1E, 0x00};

std::vector<DriverNode> make_nodes(const BenchScenario& cfg, const Options& o) {
  const drivers::can::CanLinkConfig& l = cfg.can.link;
  std::vector<DriverNode> nodes;
  for (const std::uint8_t id : l.node_ids) {
    if (absent(cfg.truth, id)) continue;
    NodeConfig nc;
    nc.node_id = id;
    nc.fd = l.fd;
    nc.current_scale_a_per_count = l.current_scale_a_per_count;
    nc.cycle_ns = static_cast<std::int64_t>(std::llround(1e9 / l.loop_rate_hz));
    nc.watchdog_cycles = l.watchdog_cycles;
    nc.heartbeat_period_ns = static_cast<std::int64_t>(l.heartbeat_period_s * 1e9);
    nc.status_period_ns = static_cast<std::int64_t>(l.status_period_s * 1e9);
    nc.controller_node_id = l.controller_node_id;
    nc.controller_heartbeat_timeout_ns = static_cast<std::int64_t>(3.0 * l.controller_heartbeat_period_s * 1e9);
    nc.temperature_c = cfg.bench.temperature_c;
    nc.supply_v = cfg.bench.supply_v;
    for (std::size_t i = 0; i < l.coils.size(); ++i) {
      if (l.coils[i].node_id != id) continue;
      nc.channels.push_back({l.coils[i].channel, static_cast<int>(i), cfg.bench.inductance_h[i],
                             cfg.bench.resistance_ohm[i], cfg.current_limit_a[static_cast<int>(i)]});
    }
    apply_truth(cfg.truth, nc);
    NodeFaults nf;
    if (o.hb_stop_node == id) nf.heartbeat_stop = {{bench_ns(o.hb_stop_at_s), kNeverNs}};
    if (o.overtemp_node == id) nf.over_temperature = {{bench_ns(o.overtemp_at_s), kNeverNs}};
    if (o.preop_node == id) nf.pre_operational = {{bench_ns(o.preop_at_s), kNeverNs}};
    if (const auto s = o.schedule.nodes.find(id); s != o.schedule.nodes.end()) merge_into(nf, s->second);
    nodes.emplace_back(nc, nf);
    if (duplicated(cfg.truth, id)) nodes.emplace_back(nc, nf);  // a second node set to the same ID
  }
  return nodes;
}

void print_counters(const std::vector<DriverNode>& nodes, const FrameFaultInjector& rx,
                    const FrameFaultInjector& tx, const TrackerFaultInjector& tracker,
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
  auto faults = [](const char* side, const FrameFaultCounters& c) {
    std::printf("bench faults %s: frames %llu dropped %llu repeated %llu corrupted %llu delayed %llu\n", side,
                static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.dropped),
                static_cast<unsigned long long>(c.repeated), static_cast<unsigned long long>(c.corrupted),
                static_cast<unsigned long long>(c.delayed));
  };
  faults("rx", rx.counters());
  faults("tx", tx.counters());
  std::printf("bench tx corrupt burst: %llu frames\n",
              static_cast<unsigned long long>(tx.counters().burst_corrupted));
  std::printf("bench rx corrupt burst: %llu frames\n",
              static_cast<unsigned long long>(rx.counters().burst_corrupted));
  std::printf("bench bus-off frames dropped %llu\n", static_cast<unsigned long long>(bus_off_dropped));
  std::printf("bench tracker: sent %llu errors %llu\n", static_cast<unsigned long long>(udp.counters().sent),
              static_cast<unsigned long long>(udp.counters().errors));
  std::printf("bench tracker faults: offset %llu nan %llu stopped %llu\n",
              static_cast<unsigned long long>(tracker.counters().offset),
              static_cast<unsigned long long>(tracker.counters().nan),
              static_cast<unsigned long long>(tracker.counters().stopped));
  std::printf("bench e2e_rejected %llu\n", static_cast<unsigned long long>(rejected));
}

/// The true matrix of a bench truth, one line, so that a test can compare an identification with it.
void print_true_actuation(const control::ActuationMatrix& a) {
  std::printf("ema-bench-sim: true actuation [T/m/A] rows");
  for (int r = 0; r < a.rows(); ++r) {
    std::printf(r ? " ;" : "");
    for (int c = 0; c < a.cols(); ++c) std::printf(" %.9g", a(r, c));
  }
  std::printf("\n");
}

sim::SimPlantConfig bench_plant(const BenchScenario& cfg) {
  // The currents come from the nodes' own L/R dynamics, so the plant's coil model is ideal.
  sim::SimPlantConfig pc = firmware::plant_config(cfg);
  pc.coil_time_constant_s = 0.0;
  pc.actuation = true_actuation(cfg);
  if (cfg.truth.still_phantom) pc.flow = control::FlowProfile{.kind = control::FlowKind::kConstant, .mean_mps = 0.0};
  return pc;
}

sim::SimSensorConfig bench_tracker(const BenchScenario& cfg, const Options& o) {
  sim::SimSensorConfig sc = cfg.sim.sensor;
  if (o.freeze_at_s) sc.freeze_after_s = *o.freeze_at_s;
  if (o.stop_at_s) sc.stop_after_s = *o.stop_at_s;
  return sc;
}

FrameFaultConfig frame_faults(FrameFaultConfig c, const Options& o, std::uint64_t seed, const FaultWindows& bursts) {
  c.delay_ns = static_cast<std::int64_t>(o.delay_ms * 1e6);
  c.seed = seed;
  c.bursts = bursts;
  return c;
}

FrameFaultConfig tx_frame_faults(const Options& o) {
  FrameFaultConfig c = frame_faults(o.tx, o, o.seed + 1, o.schedule.tx_corrupt);
  if (o.burst_at_s < kNever) c.bursts.push_back({bench_ns(o.burst_at_s), bench_ns(o.burst_at_s) + bench_ns(o.burst_for_s)});
  return c;
}

TrackerFaultConfig tracker_faults(const Options& o) {
  TrackerFaultConfig c{o.schedule.position_offset, o.schedule.position_nan, o.schedule.position_stop};
  if (o.offset_at_s < kNever) c.offset.push_back({bench_ns(o.offset_at_s), kNeverNs, o.offset_m});
  if (o.nan_at_s < kNever) c.nan.push_back({bench_ns(o.nan_at_s), kNeverNs});
  return c;
}

}  // namespace

EmulatedBench::EmulatedBench(const BenchScenario& cfg, const Options& o)
    : cfg_(cfg),
      o_(o),
      plant_(bench_plant(cfg)),
      tracker_(bench_tracker(cfg, o)),
      rx_faults_(frame_faults(o.rx, o, o.seed, o.schedule.rx_corrupt)),
      tx_faults_(tx_frame_faults(o)),
      tracker_faults_(tracker_faults(o)),
      nodes_(make_nodes(cfg, o)),
      coils_(static_cast<int>(cfg.actuation.cols())),
      currents_(control::CoilVector::Zero(coils_)) {
  drivers::can::CanSocketOptions so;
  so.interface_name = o.interface_name.value_or(cfg.can.link.interface_name);
  so.fd = cfg.can.link.fd;
  auto sr = drivers::can::CanSocket::open(so);
  if (!sr.socket) throw std::runtime_error(sr.error);
  sock_.emplace(std::move(*sr.socket));
  if (o.arbitration) arbiter_.emplace(cfg.can.link.nominal_bitrate_bps, cfg.can.link.data_bitrate_bps);
  babble_from_ns_ = static_cast<std::int64_t>(std::min(o.babble_at_s, 1e6) * 1e9);
  babble_to_ns_ = babble_from_ns_ + static_cast<std::int64_t>(o.babble_for_s * 1e9);
  if (arbiter_ && babble_to_ns_ > babble_from_ns_) {
    Frame f;
    f.id = kBabbleId;
    f.len = 8;
    std::copy(kBabbleMark.begin(), kBabbleMark.end(), f.data.begin());
    arbiter_->babble(f, babble_from_ns_, babble_to_ns_);
  }
#ifdef EMA_HAVE_IGTL
  if (o.igtl) {
    // server:PORT or client:HOST:PORT (checked by parse_options).
    drivers::igtl::PublisherOptions po;
    const std::string& v = *o.igtl;
    const auto colon = v.rfind(':');
    po.role = v.rfind("server:", 0) == 0 ? drivers::igtl::LinkRole::kServer : drivers::igtl::LinkRole::kClient;
    po.port = static_cast<std::uint16_t>(std::stoi(v.substr(colon + 1)));
    if (po.role == drivers::igtl::LinkRole::kClient) po.host = v.substr(7, colon - 7);
    po.kind = drivers::igtl::MessageKind::kTransform;
    std::string error;
    igtl_ = drivers::igtl::IgtlPublisher::create(po, error);
    if (!igtl_) throw std::runtime_error(error);
    igtl_options_ = po;
  }
#endif
  std::shared_ptr<const drivers::udp::DatagramKey> key;
  if (o.position_key_file) {
    auto kr = drivers::udp::load_key_file(*o.position_key_file);
    if (!kr.key) throw std::runtime_error(kr.error);
    key = std::move(kr.key);
  }
  auto ur = drivers::udp::UdpPositionSender::create(
      o.udp_host, static_cast<std::uint16_t>(o.udp_port > 0 ? o.udp_port : cfg.can.position_port), std::move(key));
  if (!ur.sender) throw std::runtime_error(ur.error);
  udp_ = std::move(ur.sender);
  if (o.truth) {
    truth_ = std::fopen(o.truth->c_str(), "w");
    if (!truth_) throw std::runtime_error("cannot write " + *o.truth);
    write_truth_header();
  }
  const double duration_s = o.duration_s.value_or(cfg.sim.duration_s);
  end_ns_ = duration_s > 0 ? static_cast<std::int64_t>(duration_s * 1e9) : -1;
  bus_off_from_ns_ = static_cast<std::int64_t>(std::min(o.bus_off_at_s, 1e6) * 1e9);
  bus_off_to_ns_ = bus_off_from_ns_ + static_cast<std::int64_t>(o.bus_off_for_s * 1e9);
}

EmulatedBench::~EmulatedBench() {
  if (truth_) std::fclose(truth_);
}

std::int64_t EmulatedBench::now() const { return firmware::rt::monotonic_now_ns() - epoch_ns_; }

void EmulatedBench::run(const std::atomic<bool>& stop) {
  epoch_ns_ = firmware::rt::monotonic_now_ns();
  if (!o_.quiet) {
    // The same instant on CLOCK_REALTIME, so a candump capture joins the bench's time (its truth, its stalls).
    std::printf("ema-bench-sim: %zu nodes, %d coils on %s, datagrams to %s:%d%s, epoch %lld ns CLOCK_MONOTONIC, "
                "%lld ns CLOCK_REALTIME\n",
                nodes_.size(), coils_, sock_->interface_name().c_str(), o_.udp_host.c_str(),
                o_.udp_port > 0 ? o_.udp_port : cfg_.can.position_port,
                udp_->signs() ? " (signed: version 2)" : " (version 1)", static_cast<long long>(epoch_ns_),
                static_cast<long long>(firmware::rt::realtime_at_ns(epoch_ns_)));
  }
  if (!o_.quiet && o_.tracker_clock.set()) {
    // What the tracker's stamps are, so that a test can put the controller's estimate beside the truth
    // (the truth log's t_tracker_ns column has the reading at every tick).
    const TrackerClock& c = o_.tracker_clock;
    std::printf("ema-bench-sim: tracker clock offset %.9f s, drift %.3f ppm, step %.9f s at %.6f s\n", c.offset_s,
                c.drift_ppm, c.step_s, std::isinf(c.step_at_s) ? -1.0 : c.step_at_s);
  }
  if (!o_.quiet && cfg_.truth.actuation_tpm_per_a) print_true_actuation(*cfg_.truth.actuation_tpm_per_a);
  std::fflush(stdout);
  for (auto& n : nodes_) n.power_on(0);
  send_all(0);
  while (!stop.load()) {
    std::int64_t t = now();
    if (end_ns_ >= 0 && t >= end_ns_) break;
    if (t < next_tick_) {
      wait_for_frames(next_tick_ - t);
      t = now();
    }
    receive(t);
    if (t < next_tick_) continue;
    next_tick_ += kTickNs;
    if (next_tick_ <= t) next_tick_ = t + kTickNs;  // after a stall: no burst of catch-up ticks
    forgive_own_stall(t);
    advance_physics(t);
    send_position(t);
    send_all(t);
    if (truth_) write_truth(t);
  }
  if (truth_) {
    const int rc = std::fclose(truth_);
    truth_ = nullptr;
    if (rc != 0) throw std::runtime_error("writing " + *o_.truth + " failed");
  }
}

void EmulatedBench::wait_for_frames(std::int64_t wait_ns) {
  pollfd p{sock_->native_handle(), POLLIN, 0};
  const timespec ts{0, static_cast<long>(wait_ns)};
  ppoll(&p, 1, &ts, nullptr);
}

void EmulatedBench::receive(std::int64_t t) {
  drivers::can::Received in;
  for (;;) {
    const drivers::can::RecvStatus rs = sock_->receive(in);
    if (rs == drivers::can::RecvStatus::kEmpty || rs == drivers::can::RecvStatus::kInterfaceDown ||
        rs == drivers::can::RecvStatus::kError)
      break;
    if (rs != drivers::can::RecvStatus::kFrame) continue;
    if (bus_off(t)) {
      ++bus_off_dropped_;
      continue;
    }
    if (arbiter_) arbiter_->pass(in.frame, t);
    else rx_faults_.pass(in.frame, t, incoming_);
  }
  if (arbiter_) {
    arbiter_->due(t, arrived_);
    for (const Frame& f : arrived_) {
      if (f.id == kBabbleId && std::equal(kBabbleMark.begin(), kBabbleMark.end(), f.data.begin())) {
        sock_->send(f);  // the babbler's frame took the bus: everyone on it sees it
      } else {
        rx_faults_.pass(f, t, incoming_);
      }
    }
    arrived_.clear();
  }
  rx_faults_.due(t, incoming_);
  for (const Frame& f : incoming_)
    for (auto& n : nodes_) n.on_frame(f, t);
  incoming_.clear();
}

void EmulatedBench::send_all(std::int64_t t) {
  for (auto& n : nodes_)
    for (const Frame& f : n.take_outbox()) tx_faults_.pass(f, t, outgoing_);
  tx_faults_.due(t, outgoing_);
  for (const Frame& f : outgoing_) {
    if (bus_off(t)) ++bus_off_dropped_;
    else sock_->send(f);  // a full queue drops the frame (counted by the socket); the bench never waits
  }
  outgoing_.clear();
}

void EmulatedBench::forgive_own_stall(std::int64_t t) {
  // A tick far later than asked means this process was not running; frames that arrived meanwhile were
  // queued and are processed by receive(), so only the emulator's own stall is forgiven.
  const std::int64_t late_ns = t - last_tick_ - kTickNs;
  if (last_tick_ > 0 && late_ns > kStallNs) {
    ++stalls_;
    stalled_ns_ += late_ns;
    for (auto& n : nodes_) n.forgive(late_ns, t);
  }
  last_tick_ = t;
}

void EmulatedBench::advance_physics(std::int64_t t) {
  // The tracker images the robot at its own frame instants.
  while (next_frame_ <= t) {
    plant_.advance_to(next_frame_);
    tracker_.capture(next_frame_, plant_.position_m());
    next_frame_ += tracker_.period_ns();
  }
  plant_.advance_to(t);
  for (auto& n : nodes_) {
    n.tick(t);
    for (std::size_t k = 0; k < n.config().channels.size(); ++k) {
      const NodeChannel& ch = n.config().channels[k];
      currents_[ch.physical_coil >= 0 ? ch.physical_coil : ch.coil_index] = n.current_a(k);
    }
  }
  plant_.set_current_setpoints(currents_);
  tracker_.set_now(t);
}

void EmulatedBench::send_position(std::int64_t t) {
  const auto m = tracker_.poll();
  if (!m) return;
  drivers::udp::PositionDatagram d;
  d.axes = static_cast<std::uint8_t>(cfg_.axes);
  d.sequence = m->sequence;
  // The image instant on the tracking computer's clock (--tracker-clock; CLOCK_MONOTONIC without it).
  d.timestamp_ns = o_.tracker_clock.reading_ns(epoch_ns_, m->timestamp_ns);
  if (o_.tracker_clock.set() && static_cast<double>(m->timestamp_ns) * 1e-9 >= o_.tracker_clock.step_at_s)
    ++stamps_after_step_;
  for (int k = 0; k < cfg_.axes; ++k) d.position_m[static_cast<std::size_t>(k)] = m->position_m[k];
  d.quality = static_cast<float>(m->quality);
  if (!tracker_faults_.apply(t, d)) return;
#ifdef EMA_HAVE_IGTL
  if (igtl_options_) {
    send_igtl(t, d);
    return;
  }
#endif
  udp_->send(d);
}

#ifdef EMA_HAVE_IGTL
void EmulatedBench::close_igtl() {
  if (!igtl_) return;
  igtl_sent_ += igtl_->counters().sent;
  igtl_unsent_ += igtl_->counters().unsent;
  igtl_connections_ += igtl_->counters().connections;
  igtl_.reset();
}

// The tracker as an OpenIGTLink peer: the datagram's position in millimetres (OpenIGTLink's unit) as a
// TRANSFORM, its CLOCK_MONOTONIC stamp in the header. --igtl-restart closes every socket for its span
// (a restarted tracking computer) and opens them again.
void EmulatedBench::send_igtl(std::int64_t t, const drivers::udp::PositionDatagram& d) {
  const auto from = static_cast<std::int64_t>(std::min(o_.igtl_restart_at_s, 1e6) * 1e9);
  const std::int64_t to = from + static_cast<std::int64_t>(o_.igtl_restart_for_s * 1e9);
  if (o_.igtl_restart_at_s < kNever && t >= from && t < to) {
    if (igtl_) ++igtl_restarts_;
    close_igtl();
    return;
  }
  if (!igtl_) {
    std::string error;
    igtl_ = drivers::igtl::IgtlPublisher::create(*igtl_options_, error);
    if (!igtl_) {
      std::fprintf(stderr, "ema-bench-sim: %s\n", error.c_str());
      return;
    }
  }
  Eigen::Vector3d p_mm = Eigen::Vector3d::Zero();
  for (int k = 0; k < cfg_.axes; ++k) p_mm(k) = d.position_m[static_cast<std::size_t>(k)] * 1e3;
  igtl_->send(p_mm, d.timestamp_ns);
}
#endif

void EmulatedBench::write_truth_header() {
  std::fprintf(truth_, "t_mono_ns,t_s");
  for (int k = 0; k < cfg_.axes; ++k) std::fprintf(truth_, ",y%d_m,v%d_mps,vf%d_mps", k, k, k);
  for (int j = 0; j < coils_; ++j) std::fprintf(truth_, ",i%d_a", j);
  std::fprintf(truth_, ",t_tracker_ns\n");
}

void EmulatedBench::write_truth(std::int64_t t) {
  const control::AxisVector y = plant_.position_m(), v = plant_.velocity_mps(), vf = plant_.flow_mps();
  std::fprintf(truth_, "%lld,%.6f", static_cast<long long>(epoch_ns_ + t), control::to_seconds(t));
  for (int k = 0; k < cfg_.axes; ++k) std::fprintf(truth_, ",%.9g,%.9g,%.9g", y[k], v[k], vf[k]);
  for (int j = 0; j < coils_; ++j) std::fprintf(truth_, ",%.6g", currents_[j]);
  std::fprintf(truth_, ",%lld\n", static_cast<long long>(o_.tracker_clock.reading_ns(epoch_ns_, t)));
}

void EmulatedBench::report() const {
  print_counters(nodes_, rx_faults_, tx_faults_, tracker_faults_, *udp_, bus_off_dropped_);
#ifdef EMA_HAVE_IGTL
  if (igtl_options_) {
    const std::uint64_t sent = igtl_sent_ + (igtl_ ? igtl_->counters().sent : 0);
    const std::uint64_t unsent = igtl_unsent_ + (igtl_ ? igtl_->counters().unsent : 0);
    const std::uint64_t conns = igtl_connections_ + (igtl_ ? igtl_->counters().connections : 0);
    std::printf("bench openigtlink: sent %llu unsent %llu connections %llu restarts %llu\n",
                static_cast<unsigned long long>(sent), static_cast<unsigned long long>(unsent),
                static_cast<unsigned long long>(conns), static_cast<unsigned long long>(igtl_restarts_));
  }
#endif
  if (babble_to_ns_ > babble_from_ns_)
    std::printf("bench babble: %llu frames on 0x%03x from %.3f s for %.3f s\n",
                static_cast<unsigned long long>(arbiter_->counters().babbled), kBabbleId, babble_from_ns_ * 1e-9,
                (babble_to_ns_ - babble_from_ns_) * 1e-9);
  if (arbiter_) {
    const ArbiterCounters& a = arbiter_->counters();
    std::printf("bench arbitration: %llu frames offered, %llu delivered, %llu refused by a full queue, %zu "
                "waiting, longest wait %.3f ms\n",
                static_cast<unsigned long long>(a.passed), static_cast<unsigned long long>(a.delivered),
                static_cast<unsigned long long>(a.dropped), arbiter_->waiting(), a.longest_wait_ns * 1e-6);
  }
  if (o_.tracker_clock.set()) {
    const TrackerClock& c = o_.tracker_clock;
    std::printf("bench tracker clock: offset %.9f s, drift %.3f ppm, step %.9f s at %.6f s, %llu frames stamped after the "
                "step\n",
                c.offset_s, c.drift_ppm, c.step_s, std::isinf(c.step_at_s) ? -1.0 : c.step_at_s,
                static_cast<unsigned long long>(stamps_after_step_));
  }
  std::printf("bench stalls %llu, %.3f s in total (forgiven to the watchdogs)\n",
              static_cast<unsigned long long>(stalls_), static_cast<double>(stalled_ns_) * 1e-9);
}

}  // namespace ema::bench
