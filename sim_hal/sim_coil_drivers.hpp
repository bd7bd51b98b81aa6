// The coil driver amplifiers in simulation, in process: setpoints reach the simulated coils directly.
// Faults can be injected: a node whose heartbeat stops, a node in emergency, a node that leaves operational
// (status only: the setpoints still reach the plant), bus-off, a stream of frames failing their end-to-end
// check. Each over a window [*_after_s, *_until_s) (sim_hal/fault_window.hpp): a silent heartbeat, bus-off
// and the rejections end with their window; an emergency and a node out of operational stay latched in
// the node, as on a CANopen driver, until the controller resets it (request_reset()) after the window.
#pragma once

#include "hal/coil_bus.hpp"
#include "sim_hal/fault_window.hpp"
#include "sim_hal/sim_plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace ema::sim {

/// Every time is in [s] of virtual time; a window is [*_after_s, *_until_s), until inf: for ever.
struct SimDriverFaults {
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  double heartbeat_stop_after_s = kNever;  ///< node 0 goes silent
  double heartbeat_stop_until_s = kNever;
  double emergency_after_s = kNever;  ///< node 0 over-temperature
  double emergency_until_s = kNever;
  /// node 0 leaves NMT operational without an emergency (pre-operational, still alive)
  double not_operational_after_s = kNever;
  double not_operational_until_s = kNever;
  double bus_off_after_s = kNever;
  double bus_off_until_s = kNever;
  /// [1/s] received frames failing their end-to-end check (CRC, alive counter), evenly spaced, from
  /// e2e_rejections_after_s on; 0 = none
  double e2e_rejections_per_s = 0.0;
  double e2e_rejections_after_s = 0.0;
  double e2e_rejections_until_s = kNever;
};

class SimCoilDrivers final : public hal::CoilOutput, public hal::DriverMonitor {
 public:
  SimCoilDrivers(SimPlant& plant, int nodes, const SimDriverFaults& faults)
      : plant_(plant), faults_(faults) {
    // In integer nanoseconds, so that a whole number of rejections per cycle is counted exactly.
    if (faults_.e2e_rejections_per_s > 0.0 && std::isfinite(faults_.e2e_rejections_after_s)) {
      e2e_from_ns_ = std::llround(faults_.e2e_rejections_after_s * 1e9);
      if (std::isfinite(faults_.e2e_rejections_until_s))
        e2e_until_ns_ = std::max<std::int64_t>(e2e_from_ns_, std::llround(faults_.e2e_rejections_until_s * 1e9));
    }
    report_.node_count = nodes;
    for (int i = 0; i < nodes; ++i) report_.nodes[static_cast<unsigned>(i)].node_id = static_cast<std::uint8_t>(i + 1);
    zero_ = control::CoilVector::Zero(plant.config().actuation.cols());
    delivered_a_ = zero_;
  }

  int coil_count() const override { return static_cast<int>(zero_.size()); }

  hal::WriteResult write_currents(const control::CoilVector& current_a) override {
    if (report_.bus_off) return hal::WriteResult::kBusOff;
    deliver(current_a);
    return hal::WriteResult::kOk;
  }

  hal::WriteResult write_safe_state() override {
    deliver(zero_);  // the drivers de-energize even when the bus is off
    return report_.bus_off ? hal::WriteResult::kBusOff : hal::WriteResult::kOk;
  }

  /// [A] The setpoints the coils were last given (what reached the plant; zero before the first).
  const control::CoilVector& delivered_current_a() const { return delivered_a_; }

  /// The NMT reset of every node: a latched emergency or a node out of operational is cleared at the
  /// next poll() unless its fault window is still open (then the node latches it again at once).
  void request_reset() override { reset_requested_ = true; }

  const hal::DriverReport& poll(std::int64_t now_ns) override {
    const double t_s = control::to_seconds(now_ns);
    const SimDriverFaults& f = faults_;
    for (int i = 0; i < report_.node_count; ++i) {
      auto& n = report_.nodes[static_cast<unsigned>(i)];
      if (reset_requested_) {  // the node restarts and comes back operational, its latched faults gone
        n.emergency = false;
        if (!n.operational) n.state = hal::DriverNodeStatus{}.state;  // the state it reported before
        n.operational = true;
      }
      const bool silent = i == 0 && fault_active(t_s, f.heartbeat_stop_after_s, f.heartbeat_stop_until_s);
      if (!silent) n.last_heartbeat_ns = now_ns;
      n.heartbeat_ok = !silent;
      if (i == 0 && fault_active(t_s, f.emergency_after_s, f.emergency_until_s)) n.emergency = true;
      if (i == 0 && fault_active(t_s, f.not_operational_after_s, f.not_operational_until_s)) {
        n.operational = false;
        n.state = kPreOperational;
      }
    }
    reset_requested_ = false;
    report_.bus_off = fault_active(t_s, f.bus_off_after_s, f.bus_off_until_s);
    if (now_ns >= e2e_from_ns_) {
      const double elapsed_ns = static_cast<double>(std::min(now_ns, e2e_until_ns_) - e2e_from_ns_);
      report_.e2e_rejected = static_cast<std::uint64_t>(std::floor(elapsed_ns * faults_.e2e_rejections_per_s / 1e9));
    }
    return report_;
  }

 private:
  void deliver(const control::CoilVector& current_a) {
    plant_.set_current_setpoints(current_a);
    delivered_a_ = current_a;
  }

  static constexpr std::uint8_t kPreOperational = 0x7F;  ///< CANopen NMT state, as the heartbeat reports it
  SimPlant& plant_;
  SimDriverFaults faults_;
  hal::DriverReport report_;
  control::CoilVector zero_;
  control::CoilVector delivered_a_;
  bool reset_requested_ = false;  ///< request_reset() since the last poll()
  /// [ns] start of the injected end-to-end rejections; never when none are injected
  std::int64_t e2e_from_ns_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t e2e_until_ns_ = std::numeric_limits<std::int64_t>::max();  ///< [ns] their end
};

}  // namespace ema::sim
