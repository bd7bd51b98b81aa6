// The loop's events on their way to the event log: a lock-free ring the loop pushes into
// (rt::RingEventSink) and a writer thread of their own (rt::TelemetryLogger) that commits each batch it
// drains as one transaction. Rows of the run itself (configuration, start, stop) are appended from the
// main thread while the writer thread is not running.
#pragma once

#include "firmware/event_log/event_log.hpp"
#include "firmware/rt/ring_event_sink.hpp"
#include "firmware/rt/telemetry_logger.hpp"
#include "hal/event_sink.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace ema::firmware {

/// The row of a loop event: names of its states and fault bit, its figures (docs/event-log.md).
EventRow event_row(const hal::EventRecord& e);

/// Writes each drained event into the log; a batch is one transaction, committed at flush(). A failed
/// write (disk full, I/O error) is kept as the first error and the events after it are counted, not
/// written: the loop goes on.
class EventLogWriter final : public rt::RecordWriter<hal::EventRecord> {
 public:
  EventLogWriter(EventLog& log, const rt::EventRing& ring) : log_(log), ring_(ring) {}
  /// Logger thread only.
  void write(const hal::EventRecord& e) override;
  /// Logger thread only: commits the batch.
  void flush() override;
  /// Drops this writer has logged (from the gaps in the events' sequence).
  std::uint64_t drops_logged() const { return drops_logged_; }
  /// After the writer thread stopped: a row for the drops after the last event written, if any.
  void log_trailing_drops();

  std::uint64_t written() const { return written_; }
  std::uint64_t failed() const { return failed_; }
  const std::string& error() const { return error_; }

 private:
  bool ensure_batch();
  void log_drops(std::uint64_t count, std::int64_t t_ns, std::int64_t utc_ns);

  EventLog& log_;
  const rt::EventRing& ring_;
  bool in_batch_ = false;
  std::uint64_t drops_logged_ = 0;
  std::uint64_t next_sequence_ = 1;
  std::int64_t last_t_ns_ = 0, last_utc_ns_ = 0;
  std::uint64_t written_ = 0, failed_ = 0;
  std::string error_;
};

class EventRecorder {
 public:
  /// Start-up: allocates the ring. log outlives this.
  explicit EventRecorder(EventLog& log);
  ~EventRecorder();
  EventRecorder(const EventRecorder&) = delete;
  EventRecorder& operator=(const EventRecorder&) = delete;

  /// What the loop records into (ControllerLoop::set_event_sink).
  hal::EventSink& sink() { return sink_; }
  /// Starts the writer thread (before the loop's first cycle); stop() drains what is left, commits it and
  /// joins (after the loop's last). Not from the real-time thread.
  void start();
  void stop();
  /// Appends one row as its own transaction from the calling thread, while the writer thread is not
  /// running. Throws EventLogError.
  void append_now(const EventRow& row);

  /// After stop(): loop events written, dropped because the ring was full, and lost to a failed write.
  std::uint64_t written() const { return writer_.written(); }
  std::uint64_t dropped() const { return ring_->dropped(); }
  std::uint64_t failed() const { return writer_.failed(); }
  /// After stop(): the first write error, empty when none.
  const std::string& error() const { return writer_.error(); }
  /// One summary line: "event log   FILE: N events written, M dropped (ring full)[; write failed: ...]".
  std::string summary_line() const;

 private:
  EventLog& log_;
  std::unique_ptr<rt::EventRing> ring_;
  rt::RingEventSink sink_;
  EventLogWriter writer_;
  rt::TelemetryLogger<hal::EventRecord, rt::kEventRingCapacity> logger_;
};

/// The rows of a run's start: the configuration file (its path and the SHA-256 of its bytes), the
/// settings as read (the SHA-256 of --check-config's "settings as read" text, which covers the included
/// files) and the start (the HAL and how it is paced). Throws EventLogError when the file cannot be read.
EventRow config_row(const std::string& path);
EventRow settings_row(const std::string& settings_text, std::size_t count);
EventRow start_row(const std::string& hal, const std::string& scenario_name);
/// The run's end: the verdict (or "not started"), its reason and the exit status, at loop time t_ns.
EventRow stop_row(std::int64_t t_ns, int exit_status, const std::string& verdict, const std::string& reason);

/// The SHA-256 of bytes as 64 lowercase hex digits (libsodium's crypto_hash_sha256).
std::string sha256_hex(const std::string& bytes);

/// The wall clock now, [ns] since the Unix epoch (UTC).
std::int64_t utc_now_ns();

}  // namespace ema::firmware
