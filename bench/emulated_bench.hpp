// The emulated bench on a real CAN interface: coil driver nodes (driver_node.hpp), the field stage (the
// true actuation matrix), the microrobot plant in flowing blood (sim_hal/sim_plant.hpp) and the tracking
// computer sending position datagrams over UDP (drivers/udp/), with the faults of Options injected.
//
// Time: t = CLOCK_MONOTONIC - the bench's epoch; datagram timestamps are absolute CLOCK_MONOTONIC, which
// the controller on the same host turns into its own loop time (docs/position-datagram.md), or with
// --tracker-clock a tracking computer's own clock (bench/tracker_clock.hpp, docs/clock-sync.md).
#pragma once

#include "bench/bench_config.hpp"
#include "bench/bus_arbiter.hpp"
#include "bench/driver_node.hpp"
#include "bench/frame_faults.hpp"
#include "bench/options.hpp"
#include "bench/tracker_faults.hpp"
#include "drivers/can/socketcan.hpp"
#ifdef EMA_HAVE_IGTL
#include "drivers/igtl/igtl_publisher.hpp"
#endif
#include "drivers/udp/udp_position_sender.hpp"
#include "sim_hal/sim_plant.hpp"
#include "sim_hal/sim_position_sensor.hpp"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

namespace ema::bench {

class EmulatedBench {
 public:
  /// [ns] node, plant and tracker tick: the resolution of the drivers' watchdogs.
  static constexpr std::int64_t kTickNs = 1'000'000;
  /// [ns] a tick this late means the bench process itself was not running (a stall).
  static constexpr std::int64_t kStallNs = 5'000'000;

  /// Opens the CAN interface, the UDP sender and the truth log, and builds the nodes, the plant, the
  /// tracker and the fault injectors. Throws std::runtime_error naming what could not be opened.
  EmulatedBench(const BenchScenario& cfg, const Options& options);
  ~EmulatedBench();
  EmulatedBench(const EmulatedBench&) = delete;
  EmulatedBench& operator=(const EmulatedBench&) = delete;

  /// Powers the nodes on and runs until stop is set or the duration has passed; closes the truth log.
  /// Throws std::runtime_error if the truth log could not be written completely.
  void run(const std::atomic<bool>& stop);
  /// Prints the nodes', the fault injectors' and the tracker's counters, and the bench's own stalls.
  void report() const;

 private:
  std::int64_t now() const;
  bool bus_off(std::int64_t t) const { return t >= bus_off_from_ns_ && t < bus_off_to_ns_; }
  void wait_for_frames(std::int64_t wait_ns);
  void receive(std::int64_t t);
  void send_all(std::int64_t t);
  void forgive_own_stall(std::int64_t t);
  void advance_physics(std::int64_t t);
  void send_position(std::int64_t t);
  void write_truth_header();
  void write_truth(std::int64_t t);

  const BenchScenario& cfg_;
  const Options& o_;
  std::optional<drivers::can::CanSocket> sock_;
  std::unique_ptr<drivers::udp::UdpPositionSender> udp_;
#ifdef EMA_HAVE_IGTL
  /// --igtl: the tracker on OpenIGTLink (null while --igtl-restart holds it stopped)
  std::optional<drivers::igtl::PublisherOptions> igtl_options_;
  std::unique_ptr<drivers::igtl::IgtlPublisher> igtl_;
  std::uint64_t igtl_sent_ = 0, igtl_unsent_ = 0, igtl_connections_ = 0, igtl_restarts_ = 0;
  void send_igtl(std::int64_t t, const drivers::udp::PositionDatagram& d);
  void close_igtl();
#endif
  std::FILE* truth_ = nullptr;
  sim::SimPlant plant_;
  sim::SimPositionSensor tracker_;
  std::optional<BusArbiter> arbiter_;  ///< --arbitration: frames reach the nodes at the bus's pace
  std::int64_t babble_from_ns_ = 0, babble_to_ns_ = 0;  ///< --babble: [from, to) bench time

  FrameFaultInjector rx_faults_, tx_faults_;
  TrackerFaultInjector tracker_faults_;
  std::vector<DriverNode> nodes_;
  int coils_;
  control::CoilVector currents_;
  std::int64_t epoch_ns_ = 0;
  std::int64_t end_ns_ = -1;           ///< [ns] bench time to stop at; -1 = until stopped
  std::int64_t bus_off_from_ns_ = 0, bus_off_to_ns_ = 0;
  std::uint64_t bus_off_dropped_ = 0;  ///< frames neither sent nor received while the bus was off
  std::int64_t next_tick_ = 0, next_frame_ = 0, last_tick_ = 0;
  std::uint64_t stalls_ = 0;
  std::uint64_t stamps_after_step_ = 0;  ///< frames stamped after --tracker-clock's step
  std::int64_t stalled_ns_ = 0;
  std::vector<drivers::can::Frame> incoming_, outgoing_, arrived_;
};

}  // namespace ema::bench
