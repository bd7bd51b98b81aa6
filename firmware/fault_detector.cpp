#include "firmware/fault_detector.hpp"

#include <algorithm>
#include <cmath>

namespace ema::firmware {

void FaultDetector::on_measurement(std::int64_t now_ns, const control::PositionMeasurement& m) {
  const bool finite = m.position_m.allFinite();
  // Exactly equal doubles on every axis (a non-finite one is its own fault and counts no repeat).
  const bool repeat = finite && measured_ && last_finite_ && m.position_m.head(cfg_.axes) == last_position_m_.head(cfg_.axes);
  repeated_ = repeat ? repeated_ + 1 : 0;
  measured_ = true;
  last_arrival_ns_ = now_ns;
  last_position_m_ = m.position_m;
  last_finite_ = finite;
  last_inside_ = true;
  for (int k = 0; k < cfg_.axes; ++k) {
    const double p = m.position_m[k];
    if (std::isfinite(p) && (p < cfg_.workspace_min_m[k] || p > cfg_.workspace_max_m[k])) last_inside_ = false;
  }
}

std::uint32_t FaultDetector::driver_faults(const hal::DriverReport& drivers, SupervisorState s) const {
  std::uint32_t bits = 0;
  const bool drivers_expected = s != SupervisorState::kBoot && s != SupervisorState::kWaitingForDrivers;
  // Operational is expected only where the loop keeps the drivers running: the safe state stops them.
  const bool operational_expected =
      s == SupervisorState::kIdle || s == SupervisorState::kTracking || s == SupervisorState::kHold;
  if (drivers.bus_off || drivers.interface_down) bits |= kFaultBus;
  // In every state: setpoints or NMT from someone else reach the drivers whatever this controller does,
  // and the operator must know before arming (a second controller, a babbling node, a replay).
  if (drivers.foreign_sender > foreign_sender_seen_) bits |= kFaultForeignSender;
  // In every state too: a flood starves the SYNC and the setpoints whatever the loop commands (the
  // drivers' watchdogs then de-energize the coils), and arming on a flooded bus would steer nothing.
  if (drivers.bus_overloaded) bits |= kFaultBusLoad;
  for (int i = 0; i < drivers.node_count; ++i) {
    const hal::DriverNodeStatus& n = drivers.nodes[static_cast<unsigned>(i)];
    // A node the controller has reset keeps its latched emergency until its boot-up clears it: the reset
    // is what clears it, not a new fault.
    if (n.emergency && !n.restarting) bits |= kFaultDriverEmergency;
    if (drivers_expected && !n.heartbeat_ok) bits |= kFaultDriverHeartbeat;
    // Alive but no longer operational (reset or stopped by something other than this controller, or its
    // own error behaviour): it applies no setpoints, so whatever the loop commands the robot is not
    // steered. Its heartbeat says so without any EMCY. A lost heartbeat is the other bit, not this one;
    // in fault and shutdown the controller has stopped the drivers itself.
    if (operational_expected && n.heartbeat_ok && !n.operational) bits |= kFaultDriverNotOperational;
  }
  return bits;
}

std::uint32_t FaultDetector::e2e_fault(std::uint64_t rejected_total) {
  // A leaky bucket that drains e2e_fault_count per window: isolated rejections are tolerated (and
  // counted), a burst over the threshold is a fault.
  const double fresh = static_cast<double>(rejected_total - std::min(rejected_total, last_e2e_rejected_));
  last_e2e_rejected_ = rejected_total;
  const double leak = cfg_.e2e_fault_count * static_cast<double>(cfg_.period_ns) / static_cast<double>(cfg_.e2e_window_ns);
  e2e_bucket_ = std::max(0.0, e2e_bucket_ - leak) + fresh;
  return e2e_bucket_ > cfg_.e2e_fault_count ? kFaultE2e : 0u;
}

std::uint32_t FaultDetector::detect(std::int64_t now_ns, const hal::DriverReport& drivers, SupervisorState state,
                                    const CycleEvents& events) {
  std::uint32_t bits = driver_faults(drivers, state) | e2e_fault(drivers.e2e_rejected);
  foreign_sender_seen_ = drivers.foreign_sender;
  if (events.overrun) bits |= kFaultOverrun;
  if (events.non_finite_output) bits |= kFaultNonFiniteOutput;
  if (state != SupervisorState::kBoot && state != SupervisorState::kWaitingForDrivers) {
    if (!last_finite_) bits |= kFaultPositionNonFinite;
    if (!last_inside_) bits |= kFaultPositionOutside;
  }
  if (events.closed_loop) {
    if (now_ns - last_arrival_ns_ > cfg_.position_timeout_ns) bits |= kFaultPositionStale;
    if (cfg_.position_frozen_frames > 0 && repeated_ >= cfg_.position_frozen_frames) bits |= kFaultPositionFrozen;
    if (events.estimator_unhealthy) bits |= kFaultEstimator;
  }
  return bits;
}

}  // namespace ema::firmware
