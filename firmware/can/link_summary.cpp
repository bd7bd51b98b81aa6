#include "firmware/can/link_summary.hpp"

#include <cstdio>

namespace ema::firmware::can {

void print_link_summary(const drivers::can::CanCoilBus& bus, const hal::DriverReport& r,
                        const drivers::udp::UdpPositionSource* pos, const rt::LoopStats& timing, std::int64_t epoch_ns,
                        std::int64_t epoch_realtime_ns, const EvdevView& view,
                        std::uint64_t telemetry_written, std::uint32_t fault_flags, SupervisorState state) {
  const auto& rx = bus.supervisor().counters();
  const auto& sock = bus.socket().counters();
  std::printf("hal                     can %s\n", bus.socket().interface_name().c_str());
  // Both clocks at the epoch, so a capture stamped on CLOCK_REALTIME (candump) joins the log's loop time.
  std::printf("loop epoch              %lld ns CLOCK_MONOTONIC, %lld ns CLOCK_REALTIME\n",
              static_cast<long long>(epoch_ns), static_cast<long long>(epoch_realtime_ns));
  std::printf("loop state              %s, fault flags 0x%x\n", to_string(state), fault_flags);
  std::printf("loop overruns           %llu, slips %llu\n",
              static_cast<unsigned long long>(timing.overruns.load()),
              static_cast<unsigned long long>(timing.slips.load()));
  std::printf("can e2e_rejected        %llu (wrong crc %llu, repeated %llu, wrong sequence %llu, lost %llu)\n",
              static_cast<unsigned long long>(r.e2e_rejected), static_cast<unsigned long long>(rx.e2e_wrong_crc),
              static_cast<unsigned long long>(rx.e2e_repeated),
              static_cast<unsigned long long>(rx.e2e_wrong_sequence), static_cast<unsigned long long>(rx.e2e_lost));
  std::printf("can rx                  %llu frames, %llu unknown, %llu wrong length, %llu emergencies\n",
              static_cast<unsigned long long>(rx.frames), static_cast<unsigned long long>(rx.unknown_id),
              static_cast<unsigned long long>(rx.wrong_length), static_cast<unsigned long long>(rx.emergencies));
  std::printf("can foreign sender      %llu frames on the controller's identifiers (newest 0x%03x)\n",
              static_cast<unsigned long long>(r.foreign_sender), r.foreign_sender_id);
  std::printf("can bus load            peak %.1f %% over %.0f ms windows (limit %.0f %%), %llu frames seen, "
              "%u dropped by the kernel\n",
              100.0 * r.bus_load_peak, bus.bus_load().window_ns() * 1e-6, 100.0 * bus.bus_load_limit(),
              static_cast<unsigned long long>(bus.bus_load().frames()), bus.monitor_socket().counters().rx_kernel_dropped);
  std::printf("can tx                  %llu frames, %llu queue full, %llu errors\n",
              static_cast<unsigned long long>(sock.tx_frames), static_cast<unsigned long long>(sock.tx_queue_full),
              static_cast<unsigned long long>(sock.tx_errors));
  std::printf("can link                bus_off %d, interface_down %d\n", r.bus_off ? 1 : 0, r.interface_down ? 1 : 0);
  for (int i = 0; i < r.node_count; ++i) {
    const hal::DriverNodeStatus& n = r.nodes[static_cast<unsigned>(i)];
    std::printf("driver node %-3u         heartbeat_ok %d, emergency %d (0x%04x), state 0x%02x, flags 0x%04x\n",
                n.node_id, n.heartbeat_ok ? 1 : 0, n.emergency ? 1 : 0, n.emergency_code, n.state, n.error_flags);
  }
  if (pos) {
    const hal::PositionSourceStats ps = pos->stats();
    const auto& pc = pos->counters();
    std::printf("position                %llu received, %llu malformed, %llu non-finite, %llu duplicate, "
                "%llu reordered, %llu superseded\n",
                static_cast<unsigned long long>(ps.received), static_cast<unsigned long long>(ps.rejected_malformed),
                static_cast<unsigned long long>(ps.rejected_non_finite),
                static_cast<unsigned long long>(ps.rejected_duplicate),
                static_cast<unsigned long long>(ps.rejected_reordered), static_cast<unsigned long long>(pc.superseded));
    // The stream's authentication and replay rejections, each by name (docs/position-datagram.md).
    std::printf("position auth           %s, %llu bad MAC, %llu unauthenticated, %llu not allowed, %llu too old, "
                "%llu capped polls\n",
                pos->authenticated() ? "keyed" : "no key",
                static_cast<unsigned long long>(pc.bad_mac), static_cast<unsigned long long>(pc.unauthenticated),
                static_cast<unsigned long long>(pc.not_allowed), static_cast<unsigned long long>(pc.too_old),
                static_cast<unsigned long long>(pc.capped_polls));
    // The rule that put the stamps on the loop's clock ([can] position_clock); with "estimated", the
    // estimate of the tracker's clock at the newest stamp (docs/clock-sync.md), so that a test that knows
    // the tracker's true clock can judge it.
    const drivers::clock_sync::TimestampMapper& clock = pos->clock();
    if (clock.mode() == drivers::clock_sync::ClockMode::kEstimated && clock.estimator().valid()) {
      const drivers::clock_sync::ClockOffsetEstimator& e = clock.estimator();
      std::printf("position clock          estimated, local - remote %lld ns at remote %lld ns, drift %.3f ppm, "
                  "%llu steps, %llu held out, %zu pairs\n",
                  static_cast<long long>(e.offset_ns(pos->newest_stamp_ns())),
                  static_cast<long long>(pos->newest_stamp_ns()), e.drift() * 1e6,
                  static_cast<unsigned long long>(e.steps()), static_cast<unsigned long long>(e.suspects()),
                  e.size());
    } else {
      std::printf("position clock          %s\n", drivers::clock_sync::to_string(clock.mode()));
    }
  }
  if (const drivers::input::EvdevJoystick* evdev = view.device()) {
    // Counters of the device in use at exit (after a reopen, of the newest one).
    const drivers::input::InputCounters ic = evdev->counters();
    std::printf("joystick                evdev, %s, %llu events, %llu frames, %llu drops, %llu resyncs",
                evdev->disconnect_reason() == drivers::input::Disconnect::kNone
                    ? "connected"
                    : drivers::input::to_string(evdev->disconnect_reason()),
                static_cast<unsigned long long>(ic.events), static_cast<unsigned long long>(ic.frames),
                static_cast<unsigned long long>(ic.drops), static_cast<unsigned long long>(ic.resyncs));
    if (view.reopening)
      std::printf(", %llu reopens (%llu attempts failed)",
                  static_cast<unsigned long long>(view.reopening->reopens()),
                  static_cast<unsigned long long>(view.reopening->failed_attempts()));
    std::printf("\n");
  } else {
    std::printf("joystick                scripted ([sim.joystick])\n");
  }
  std::printf("telemetry               %llu records written\n",
              static_cast<unsigned long long>(telemetry_written));
}

}  // namespace ema::firmware::can
