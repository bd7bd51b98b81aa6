// The controller's side of the live view: turns the loop's records, drained by the logger thread, into
// the telemetry stream of docs/telemetry.md (a decimated sample every 1/rate_hz of loop time, and an
// event for every state change, latched fault and reset) and sends it without ever waiting.
//
// Calling context: the logger thread only (the loop never sees this class); it never blocks, and a
// datagram the kernel cannot take at once is dropped and counted.
#pragma once

#include "drivers/telemetry/telemetry_datagram.hpp"
#include "drivers/telemetry/telemetry_sender.hpp"
#include "firmware/config/config.hpp"
#include "firmware/rt/loop_summary.hpp"
#include "hal/telemetry.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <memory>
#include <optional>
#include <string>

namespace ema::firmware {

/// The loop's timing since start, read when a sample is built; empty in virtual time (nothing paces it).
using LoopTimingReader = std::function<std::optional<rt::TimingSnapshot>()>;

/// Counters of one publisher.
struct PublisherCounters {
  std::uint64_t samples = 0;      ///< sample datagrams sent
  std::uint64_t events = 0;       ///< event datagrams sent
  std::uint64_t dropped = 0;      ///< datagrams the kernel did not take (buffer full, other errors)
  std::uint64_t unreachable = 0;  ///< datagrams refused because nobody listened (ICMP port unreachable)
};

/// Builds the samples and events of docs/telemetry.md from records; pure, so it is tested without a socket.
class TelemetryStream {
 public:
  /// session: a value of this start (a restarted controller sends another). Start-up only.
  TelemetryStream(const ControllerConfig& cfg, std::uint32_t session);

  /// Sees every record in order; calls emit(bytes) for each datagram due (events before the sample of the
  /// same cycle). ring_dropped: the loop's dropped records so far; timing: the loop's figures, or empty.
  template <class Emit>
  void on_record(const hal::TelemetryRecord& r, std::uint64_t ring_dropped, const std::optional<rt::TimingSnapshot>& timing,
                 std::uint64_t send_failed, Emit&& emit);

  /// The sample the next due cycle would send (for tests and the monitor's round trip).
  drivers::telemetry::TelemetrySample make_sample(const hal::TelemetryRecord& r, std::uint64_t ring_dropped,
                                                  const std::optional<rt::TimingSnapshot>& timing,
                                                  std::uint64_t send_failed);
  /// Loop time of the next sample: samples fall on a grid of 1/rate_hz from the first record.
  bool sample_due(std::int64_t t_ns) const { return t_ns >= next_sample_ns_; }

 private:
  /// The events one record brings (state change, latched faults, reset), written through emit.
  template <class Emit>
  void emit_events(const hal::TelemetryRecord& r, Emit& emit);
  void update_tracker_rate(const hal::TelemetryRecord& r);
  drivers::telemetry::Header next_header(std::int64_t t_ns) { return {{}, session_, sequence_++, t_ns}; }

  const ControllerConfig& cfg_;
  std::uint32_t session_;
  std::uint32_t sequence_ = 0;
  std::int64_t period_ns_;
  std::int64_t next_sample_ns_ = std::numeric_limits<std::int64_t>::min();
  bool first_ = true;
  std::uint64_t records_ = 0;  ///< records seen (the loop's cycles where no timing counts them)
  std::uint8_t last_state_ = 0;
  std::uint32_t last_faults_ = 0;
  std::int64_t rate_window_start_ns_ = 0;
  std::uint64_t rate_window_measurements_ = 0;
  double tracker_rate_hz_;
  std::array<int, drivers::telemetry::kMaxCoils> coil_node_index_{};  ///< -1: no node (simulation)
  std::array<std::uint8_t, drivers::telemetry::kMaxDatagramLen> buf_{};
};

/// The stream and its socket: what the logger thread's writer calls.
class TelemetryPublisher {
 public:
  struct CreateResult {
    std::unique_ptr<TelemetryPublisher> publisher;
    std::string error;  ///< names the destination and the reason
  };
  /// The destination of cfg.telemetry. Start-up only (allocates).
  static CreateResult create(const ControllerConfig& cfg, LoopTimingReader timing);

  /// Every record the logger thread drains, in order. Logger thread; never blocks.
  void publish(const hal::TelemetryRecord& r, std::uint64_t ring_dropped);

  const PublisherCounters& counters() const { return counters_; }
  /// One line for the exit summary: destination, rate, datagrams sent and dropped.
  std::string summary_line() const;

 private:
  TelemetryPublisher(const ControllerConfig& cfg, std::unique_ptr<drivers::telemetry::TelemetrySender> sender,
                     LoopTimingReader timing, std::uint32_t session);

  const ControllerConfig& cfg_;
  std::unique_ptr<drivers::telemetry::TelemetrySender> sender_;
  LoopTimingReader timing_;
  TelemetryStream stream_;
  std::optional<rt::TimingSnapshot> timing_cache_;
  std::int64_t timing_read_ns_ = 0;  ///< [ns] loop time of timing_cache_
  PublisherCounters counters_;
};

template <class Emit>
void TelemetryStream::emit_events(const hal::TelemetryRecord& r, Emit& emit) {
  namespace tlm = drivers::telemetry;
  const std::uint32_t new_faults = r.fault_flags & ~last_faults_;
  if (first_ || r.state != last_state_) {
    const tlm::TelemetryEvent e{tlm::EventType::kStateChange, first_ ? std::uint8_t{255} : last_state_, r.state,
                                r.fault_flags, 0};
    emit(std::span<const std::uint8_t>(buf_.data(), tlm::encode_event(next_header(r.t_ns), e, buf_)), true);
  }
  if (new_faults != 0) {
    const tlm::TelemetryEvent e{tlm::EventType::kFault, last_state_, r.state, r.fault_flags, new_faults};
    emit(std::span<const std::uint8_t>(buf_.data(), tlm::encode_event(next_header(r.t_ns), e, buf_)), true);
  }
  if (!first_ && last_faults_ != 0 && r.fault_flags == 0) {
    const tlm::TelemetryEvent e{tlm::EventType::kReset, last_state_, r.state, 0, 0};
    emit(std::span<const std::uint8_t>(buf_.data(), tlm::encode_event(next_header(r.t_ns), e, buf_)), true);
  }
  first_ = false;
  last_state_ = r.state;
  last_faults_ = r.fault_flags;
}

template <class Emit>
void TelemetryStream::on_record(const hal::TelemetryRecord& r, std::uint64_t ring_dropped,
                                const std::optional<rt::TimingSnapshot>& timing, std::uint64_t send_failed,
                                Emit&& emit) {
  ++records_;
  update_tracker_rate(r);
  emit_events(r, emit);
  if (!sample_due(r.t_ns)) return;
  // On the grid from the first sample; after a gap (dropped records) the grid restarts at this cycle.
  next_sample_ns_ = (next_sample_ns_ == std::numeric_limits<std::int64_t>::min() || r.t_ns >= next_sample_ns_ + period_ns_)
                        ? r.t_ns + period_ns_
                        : next_sample_ns_ + period_ns_;
  const drivers::telemetry::TelemetrySample s = make_sample(r, ring_dropped, timing, send_failed);
  emit(std::span<const std::uint8_t>(buf_.data(), drivers::telemetry::encode_sample(next_header(r.t_ns), s, buf_)),
       false);
}

}  // namespace ema::firmware
