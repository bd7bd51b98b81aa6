#include "firmware/controller_loop.hpp"

#include <algorithm>
#include <cmath>

namespace ema::firmware {

ControllerLoop::ControllerLoop(const LoopConfig& cfg, const LoopPorts& ports,
                               control::StateEstimator& estimator, control::ControlStack& stack,
                               control::ReferenceShaper& shaper)
    : cfg_(cfg), ports_(ports), estimator_(estimator), stack_(stack), shaper_(shaper) {
  record_.axes = cfg_.axes;
  record_.coils = ports_.coils.coil_count();
  zero_a_ = control::CoilVector::Zero(ports_.coils.coil_count());
}

const control::AxisVector& ControllerLoop::waypoint_target(double t_s) {
  while (waypoint_index_ + 1 < cfg_.waypoint_count && cfg_.waypoints[waypoint_index_ + 1].t_s <= t_s)
    ++waypoint_index_;
  return cfg_.waypoints[waypoint_index_].position_m;
}

std::uint32_t ControllerLoop::detect_faults(std::int64_t now, const hal::DriverReport& drivers, bool closed_loop,
                                            bool estimator_unhealthy) {
  std::uint32_t bits = 0;
  const SupervisorState s = supervisor_.state();
  const bool drivers_expected = s != SupervisorState::kBoot && s != SupervisorState::kWaitingForDrivers;
  // Operational is expected only where the loop keeps the drivers running: the safe state stops them.
  const bool operational_expected =
      s == SupervisorState::kIdle || s == SupervisorState::kTracking || s == SupervisorState::kHold;
  if (drivers.bus_off || drivers.interface_down) bits |= kFaultBus;
  for (int i = 0; i < drivers.node_count; ++i) {
    const hal::DriverNodeStatus& n = drivers.nodes[static_cast<unsigned>(i)];
    if (n.emergency) bits |= kFaultDriverEmergency;
    if (drivers_expected && !n.heartbeat_ok) bits |= kFaultDriverHeartbeat;
    // Alive but no longer operational (reset or stopped by something other than this controller, or its
    // own error behaviour): it applies no setpoints, so whatever the loop commands the robot is not
    // steered. Its heartbeat says so without any EMCY. A lost heartbeat is the other bit, not this one;
    // in fault and shutdown the controller has stopped the drivers itself.
    if (operational_expected && n.heartbeat_ok && !n.operational) bits |= kFaultDriverNotOperational;
  }
  // End-to-end rejections: a leaky bucket that drains e2e_fault_count per window, so isolated rejections
  // are tolerated (and counted) while a burst over the threshold is a fault.
  const std::uint64_t rejected = drivers.e2e_rejected;
  const double fresh = static_cast<double>(rejected - std::min(rejected, last_e2e_rejected_));
  last_e2e_rejected_ = rejected;
  const double leak = cfg_.e2e_fault_count * control::to_seconds(cfg_.period_ns) / cfg_.e2e_window_s;
  e2e_bucket_ = std::max(0.0, e2e_bucket_ - leak) + fresh;
  if (e2e_bucket_ > cfg_.e2e_fault_count) bits |= kFaultE2e;
  if (overrun_.exchange(false, std::memory_order_relaxed)) bits |= kFaultOverrun;
  if (pending_non_finite_) bits |= kFaultNonFiniteOutput;
  pending_non_finite_ = false;
  if (drivers_expected) {
    if (!last_position_finite_) bits |= kFaultPositionNonFinite;
    if (!last_position_inside_) bits |= kFaultPositionOutside;
  }
  if (closed_loop) {
    if (now - last_measurement_arrival_ns_ > cfg_.position_timeout_ns) bits |= kFaultPositionStale;
    if (estimator_unhealthy) bits |= kFaultEstimator;
  }
  return bits;
}

void ControllerLoop::command_zero(bool safe_state) {
  const SupervisorState prev = static_cast<SupervisorState>(record_.state);
  const bool entering = prev != SupervisorState::kFault && prev != SupervisorState::kShutdown;
  // The safe state (zero current and the drivers told to stop) is sent on entry; afterwards zero
  // setpoints keep flowing so every driver sees a live, de-energized controller.
  if (safe_state && entering) ports_.coils.write_safe_state();
  else ports_.coils.write_currents(zero_a_);
  applied_u_tpm_.setZero();
}

void ControllerLoop::cycle() {
  const std::int64_t now = ports_.clock.now_ns();
  const double t_s = control::to_seconds(now);
  ++cycles_;
  ports_.watchdog.kick();
  const hal::JoystickState js = ports_.joystick.read();
  const std::optional<control::PositionMeasurement> meas = ports_.position.poll();
  const hal::DriverReport& drivers = ports_.drivers.poll(now);

  if (meas) {
    last_measurement_arrival_ns_ = now;
    last_position_finite_ = meas->position_m.allFinite();
    last_position_inside_ = true;
    // A non-finite coordinate is its own fault, not also "outside".
    for (int k = 0; k < cfg_.axes; ++k) {
      const double p = meas->position_m[k];
      if (std::isfinite(p) && (p < cfg_.workspace_min_m[k] || p > cfg_.workspace_max_m[k])) last_position_inside_ = false;
    }
  }
  const bool usable = meas && last_position_finite_ && last_position_inside_ && meas->quality > 0.0;
  // The estimator runs from the first usable measurement on, in every state (with the gradient actually
  // applied, zero when disarmed), so it has converged when the operator arms.
  if (!estimator_started_) {
    if (usable) {
      estimator_.reset(*meas);
      estimator_started_ = true;
    }
  } else {
    estimator_.propagate(now, applied_u_tpm_);
    if (usable) estimator_.add_measurement(*meas);
  }

  const SupervisorState before = supervisor_.state();
  const bool was_closed = before == SupervisorState::kTracking || before == SupervisorState::kHold;
  const control::EstimatorHealth health = estimator_.health();
  const bool estimator_unhealthy = cfg_.estimator_faults && (health.starved || health.diverged);
  SupervisorInputs in;
  in.faults = detect_faults(now, drivers, was_closed, estimator_unhealthy);
  in.drivers_ready = drivers.all_healthy();
  in.estimator_ready = estimator_started_ && !estimator_unhealthy;
  in.position_valid = estimator_started_ && now - last_measurement_arrival_ns_ <= cfg_.position_timeout_ns &&
                      last_position_finite_ && last_position_inside_;
  in.deadman = js.deadman && js.connected && now - js.timestamp_ns <= cfg_.joystick_timeout_ns;
  in.reset_request = js.reset;
  in.shutdown_request = shutdown_.load(std::memory_order_relaxed);
  const SupervisorDecision& d = supervisor_.step(in);
  if (d.reset_drivers) ports_.drivers.request_reset();

  record_.t_ns = now;
  record_.saturated = false;
  record_.authority_ok = true;
  bool energized = false;
  if (d.closed_loop) {
    const control::StateEstimate est = estimator_.estimate();
    if (d.start_tracking) {
      // Bumpless: the reference and the integral start from where the robot is.
      shaper_.reset(est.position_m);
      stack_.reset();
    }
    control::AxisVector deflection = control::AxisVector::Zero();
    for (int k = 0; k < cfg_.axes; ++k) deflection[k] = js.deflection[static_cast<unsigned>(k)];
    const control::Reference& ref =
        (cfg_.reference_mode == ReferenceMode::kWaypoints && d.operator_moves)
            ? shaper_.step_to(waypoint_target(t_s))
            : shaper_.step_rate(deflection, d.operator_moves && cfg_.reference_mode == ReferenceMode::kJoystick);
    const control::ControlCycle& c = stack_.step(ref, est);
    record_.y_m = est.position_m;
    record_.yd_m = ref.position_m;
    record_.yd_dot_mps = ref.velocity_mps;
    record_.e_m = c.glc.error_m;
    record_.vhat_mps = est.velocity_mps;
    record_.vfhat_mps = est.flow_mps;
    record_.uraw_tpm = c.glc.request_tpm;
    record_.v_outer_m = c.glc.outer_v_m;
    record_.saturated = c.saturated;
    record_.authority_ok = c.authority_ok;
    if (c.non_finite) {
      // Zero current now; the fault latches in the supervisor's next step through the pending bit.
      pending_non_finite_ = true;
    } else {
      ports_.coils.write_currents(c.alloc.current_a);
      applied_u_tpm_ = c.applied_tpm;
      record_.current_a.head(c.alloc.current_a.size()) = c.alloc.current_a;
      energized = true;
    }
  } else {
    const control::StateEstimate est = estimator_.estimate();
    record_.y_m = est.position_m;
    record_.vhat_mps = est.velocity_mps;
    record_.vfhat_mps = est.flow_mps;
  }
  if (!energized) {
    command_zero(d.safe_state || pending_non_finite_);
    record_.current_a.setZero();
  }
  record_.u_tpm = applied_u_tpm_;
  record_.state = static_cast<std::uint8_t>(d.state);
  record_.fault_flags = d.latched_faults;
  ports_.telemetry.record(record_);
}

}  // namespace ema::firmware
