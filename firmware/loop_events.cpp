#include "firmware/loop_events.hpp"

#include "control/types.hpp"

namespace ema::firmware {
namespace {

hal::EventRecord base_event(hal::EventKind kind, const SupervisedCycle& c) {
  hal::EventRecord e;
  e.kind = kind;
  e.t_ns = c.now_ns;
  e.prev_state = static_cast<std::uint8_t>(c.before);
  e.state = static_cast<std::uint8_t>(c.decision->state);
  return e;
}

/// The first node of the report that pred picks; nullptr when none does.
template <typename Pred>
const hal::DriverNodeStatus* first_node(const hal::DriverReport& r, Pred pred) {
  for (int i = 0; i < r.node_count; ++i)
    if (pred(r.nodes[static_cast<unsigned>(i)])) return &r.nodes[static_cast<unsigned>(i)];
  return nullptr;
}

hal::ResetRefusal reset_outcome(const SupervisedCycle& c) {
  const SupervisorDecision& d = *c.decision;
  if (c.inputs->shutdown_request) return hal::ResetRefusal::kShuttingDown;
  if (d.reset_drivers) return hal::ResetRefusal::kAccepted;
  if (d.state != SupervisorState::kFault) return hal::ResetRefusal::kNotInFault;
  // The supervisor's order: the deadman first, then a fault present in this cycle.
  if (c.inputs->deadman) return hal::ResetRefusal::kDeadmanHeld;
  return hal::ResetRefusal::kFaultPresent;
}

}  // namespace

hal::EventRecord fault_event(std::uint32_t bit, const SupervisedCycle& c) {
  hal::EventRecord e = base_event(hal::EventKind::kFault, c);
  e.fault_bits = bit;
  const hal::DriverReport& r = *c.drivers;
  const FaultDetector& det = *c.detector;
  const hal::TelemetryRecord& rec = *c.record;
  switch (bit) {
    case kFaultDriverHeartbeat:
      if (const auto* n = first_node(r, [](const hal::DriverNodeStatus& s) { return !s.heartbeat_ok; })) {
        e.node = n->node_id;
        // [s] since its newest heartbeat; none when it never sent one
        if (n->last_heartbeat_ns > 0) e.figure[0] = control::to_seconds(c.now_ns - n->last_heartbeat_ns);
      }
      break;
    case kFaultDriverEmergency:
      if (const auto* n = first_node(r, [](const hal::DriverNodeStatus& s) { return s.emergency; })) {
        e.node = n->node_id;
        e.code = n->emergency_code;
      }
      break;
    case kFaultDriverNotOperational:
      if (const auto* n = first_node(r, [](const hal::DriverNodeStatus& s) { return s.heartbeat_ok && !s.operational; })) {
        e.node = n->node_id;
        e.code = n->state;  // the NMT state its heartbeat reports
      }
      break;
    case kFaultBus: e.code = (r.bus_off ? 1 : 0) | (r.interface_down ? 2 : 0); break;
    case kFaultForeignSender:
      e.code = r.foreign_sender_id;  // the identifier of the newest such frame
      e.figure[0] = static_cast<double>(r.foreign_sender);
      break;
    case kFaultE2e:
      e.code = static_cast<std::int64_t>(r.e2e_rejected);
      e.figure[0] = det.e2e_level();
      e.figure[1] = det.config().e2e_fault_count;
      break;
    case kFaultPositionStale:
      e.figure[0] = control::to_seconds(c.now_ns - det.last_arrival_ns());
      e.figure[1] = control::to_seconds(det.config().position_timeout_ns);
      break;
    case kFaultPositionFrozen:
      e.figure[0] = static_cast<double>(det.repeated_frames());
      e.figure[1] = static_cast<double>(det.config().position_frozen_frames);
      break;
    case kFaultPositionNonFinite:
    case kFaultPositionOutside:
      for (int k = 0; k < det.config().axes && k < 3; ++k) e.figure[static_cast<unsigned>(k)] = det.last_position_m()[k];
      break;
    case kFaultEstimator:
      e.code = (rec.estimator_starved ? 1 : 0) | (rec.estimator_diverged ? 2 : 0);
      e.figure[0] = rec.estimator_age_s;
      e.figure[1] = rec.estimator_sigma_m;
      e.figure[2] = rec.estimator_nis;
      break;
    default: break;  // non-finite output, overrun: the bit says everything the cycle knows
  }
  return e;
}

void report_cycle_events(hal::EventSink& sink, const SupervisedCycle& c) {
  const SupervisorDecision& d = *c.decision;
  const std::uint32_t latched = d.latched_faults & ~c.latched_before;
  for (std::uint32_t bit = 1; bit != 0; bit <<= 1)
    if (latched & bit) sink.record(fault_event(bit, c));
  if (d.reset_pressed) {
    hal::EventRecord e = base_event(hal::EventKind::kReset, c);
    e.code = static_cast<std::int64_t>(reset_outcome(c));
    e.fault_bits = c.inputs->faults;
    sink.record(e);
  }
  if (d.state != c.before) sink.record(base_event(hal::EventKind::kState, c));
}

}  // namespace ema::firmware
