// The coil driver amplifiers in simulation, in process: setpoints reach the simulated coils directly.
// Faults can be injected: a node whose heartbeat stops, a node in emergency, a node that leaves operational
// (status only: the setpoints still reach the plant), bus-off, a stream of frames failing their end-to-end
// check.
#pragma once

#include "hal/coil_bus.hpp"
#include "sim_hal/sim_plant.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace ema::sim {

struct SimDriverFaults {
  double heartbeat_stop_after_s = std::numeric_limits<double>::infinity();  ///< node 0 goes silent
  double emergency_after_s = std::numeric_limits<double>::infinity();       ///< node 0 over-temperature
  /// node 0 leaves NMT operational without an emergency (pre-operational, still alive)
  double not_operational_after_s = std::numeric_limits<double>::infinity();
  double bus_off_after_s = std::numeric_limits<double>::infinity();
  /// [1/s] received frames failing their end-to-end check (CRC, alive counter), evenly spaced, from
  /// e2e_rejections_after_s on; 0 = none
  double e2e_rejections_per_s = 0.0;
  double e2e_rejections_after_s = 0.0;  ///< [s]
};

class SimCoilDrivers final : public hal::CoilOutput, public hal::DriverMonitor {
 public:
  SimCoilDrivers(SimPlant& plant, int nodes, const SimDriverFaults& faults)
      : plant_(plant), faults_(faults) {
    // In integer nanoseconds, so that a whole number of rejections per cycle is counted exactly.
    if (faults_.e2e_rejections_per_s > 0.0 && std::isfinite(faults_.e2e_rejections_after_s))
      e2e_from_ns_ = std::llround(faults_.e2e_rejections_after_s * 1e9);
    report_.node_count = nodes;
    for (int i = 0; i < nodes; ++i) report_.nodes[static_cast<unsigned>(i)].node_id = static_cast<std::uint8_t>(i + 1);
    zero_ = control::CoilVector::Zero(plant.config().actuation.cols());
  }

  int coil_count() const override { return static_cast<int>(zero_.size()); }

  hal::WriteResult write_currents(const control::CoilVector& current_a) override {
    if (report_.bus_off) return hal::WriteResult::kBusOff;
    plant_.set_current_setpoints(current_a);
    return hal::WriteResult::kOk;
  }

  hal::WriteResult write_safe_state() override {
    plant_.set_current_setpoints(zero_);  // the drivers de-energize even when the bus is off
    return report_.bus_off ? hal::WriteResult::kBusOff : hal::WriteResult::kOk;
  }

  const hal::DriverReport& poll(std::int64_t now_ns) override {
    const double t_s = control::to_seconds(now_ns);
    for (int i = 0; i < report_.node_count; ++i) {
      auto& n = report_.nodes[static_cast<unsigned>(i)];
      const bool silent = (i == 0 && t_s >= faults_.heartbeat_stop_after_s);
      if (!silent) n.last_heartbeat_ns = now_ns;
      n.heartbeat_ok = !silent;
      if (i == 0 && t_s >= faults_.emergency_after_s) n.emergency = true;
      if (i == 0 && t_s >= faults_.not_operational_after_s) {
        n.operational = false;
        n.state = kPreOperational;
      }
    }
    report_.bus_off = t_s >= faults_.bus_off_after_s;
    if (now_ns >= e2e_from_ns_) {
      const double elapsed_ns = static_cast<double>(now_ns - e2e_from_ns_);
      report_.e2e_rejected = static_cast<std::uint64_t>(std::floor(elapsed_ns * faults_.e2e_rejections_per_s / 1e9));
    }
    return report_;
  }

 private:
  static constexpr std::uint8_t kPreOperational = 0x7F;  ///< CANopen NMT state, as the heartbeat reports it
  SimPlant& plant_;
  SimDriverFaults faults_;
  hal::DriverReport report_;
  control::CoilVector zero_;
  /// [ns] start of the injected end-to-end rejections; never when none are injected
  std::int64_t e2e_from_ns_ = std::numeric_limits<std::int64_t>::max();
};

}  // namespace ema::sim
