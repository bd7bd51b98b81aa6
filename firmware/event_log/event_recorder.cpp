#include "firmware/event_log/event_recorder.hpp"

#include "firmware/supervisor.hpp"

#include <sodium.h>
#include <time.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace ema::firmware {
namespace {

const char* state_name(std::uint8_t s) { return to_string(static_cast<SupervisorState>(s)); }

std::string fault_names(std::uint32_t bits) {
  char buf[256];
  return describe_faults(bits, buf, sizeof buf);
}

std::string reset_detail(const hal::EventRecord& e) {
  switch (static_cast<hal::ResetRefusal>(e.code)) {
    case hal::ResetRefusal::kAccepted: return "faults cleared, drivers restarted";
    case hal::ResetRefusal::kNotInFault: return "nothing latched";
    case hal::ResetRefusal::kDeadmanHeld: return "deadman held";
    case hal::ResetRefusal::kFaultPresent: return "fault present: " + fault_names(e.fault_bits);
    case hal::ResetRefusal::kShuttingDown: return "shutting down";
  }
  return "?";
}

}  // namespace

std::int64_t utc_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

EventRow event_row(const hal::EventRecord& e) {
  EventRow r;
  r.t_ns = e.t_ns;
  r.utc_ns = e.utc_ns;
  r.state = e.state;
  switch (e.kind) {
    case hal::EventKind::kState:
      r.kind = "state";
      r.subject = state_name(e.state);
      r.detail = std::string("from ") + state_name(e.prev_state);
      break;
    case hal::EventKind::kFault:
      r.kind = "fault";
      r.subject = fault_names(e.fault_bits);
      r.detail = std::string("latched in ") + state_name(e.prev_state);
      r.code = e.code;
      break;
    case hal::EventKind::kReset:
      r.kind = "reset";
      r.subject = e.code == 0 ? "accepted" : "refused";
      r.detail = reset_detail(e);
      r.code = e.code;
      break;
  }
  if (e.node >= 0) r.node = e.node;
  for (unsigned i = 0; i < 3; ++i)
    if (e.figure[i] == e.figure[i]) r.figure[i] = e.figure[i];  // NaN: none
  return r;
}

bool EventLogWriter::ensure_batch() {
  if (!error_.empty()) return false;
  if (in_batch_) return true;
  try {
    log_.begin();
    in_batch_ = true;
  } catch (const EventLogError& e) {
    error_ = e.what();
  }
  return in_batch_;
}

void EventLogWriter::log_drops(std::uint64_t count, std::int64_t t_ns, std::int64_t utc_ns) {
  drops_logged_ += count;
  if (!ensure_batch()) return;
  EventRow r;
  r.kind = "dropped";
  r.subject = "events";
  r.code = static_cast<std::int64_t>(count);
  r.detail = std::to_string(count) + " loop events dropped here: the ring was full";
  r.t_ns = t_ns;
  r.utc_ns = utc_ns;
  try {
    log_.append(r);
  } catch (const EventLogError& e) {
    error_ = e.what();
  }
}

void EventLogWriter::write(const hal::EventRecord& e) {
  // The sink numbers every event it is offered: a gap is the events the full ring refused, just before e.
  if (e.sequence > next_sequence_) log_drops(e.sequence - next_sequence_, e.t_ns, e.utc_ns);
  next_sequence_ = e.sequence + 1;
  last_t_ns_ = e.t_ns;
  last_utc_ns_ = e.utc_ns;
  if (!ensure_batch()) {
    ++failed_;
    return;
  }
  try {
    log_.append(event_row(e));
    ++written_;
  } catch (const EventLogError& err) {
    error_ = err.what();
    ++failed_;
  }
}

void EventLogWriter::flush() {
  if (!in_batch_) return;
  in_batch_ = false;
  try {
    log_.commit();
  } catch (const EventLogError& e) {
    if (error_.empty()) error_ = e.what();
  }
}

void EventLogWriter::log_trailing_drops() {
  const std::uint64_t trailing = ring_.dropped() - drops_logged_;
  if (trailing > 0) {
    log_drops(trailing, last_t_ns_, last_utc_ns_);
    next_sequence_ += trailing;  // those numbers are accounted for: the next event shows no gap for them
  }
  flush();
}

EventRecorder::EventRecorder(EventLog& log)
    : log_(log), ring_(std::make_unique<rt::EventRing>()), sink_(*ring_), writer_(log, *ring_),
      logger_(*ring_, writer_) {}

EventRecorder::~EventRecorder() { stop(); }

void EventRecorder::start() { logger_.start(); }

void EventRecorder::stop() {
  logger_.stop();
  writer_.log_trailing_drops();
}

void EventRecorder::append_now(const EventRow& row) { log_.append(row); }

std::string EventRecorder::summary_line() const {
  char line[160];
  std::snprintf(line, sizeof line, "event log               %s: %" PRIu64 " events written, %" PRIu64
                " dropped (ring full)", log_.path().c_str(), written(), dropped());
  std::string out = line;
  if (!error().empty()) out += "; write failed, " + std::to_string(failed()) + " events lost: " + error();
  return out + "\n";
}

std::string sha256_hex(const std::string& bytes) {
  if (sodium_init() < 0) throw EventLogError("libsodium: sodium_init failed");
  unsigned char digest[crypto_hash_sha256_BYTES];
  crypto_hash_sha256(digest, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
  char hex[2 * crypto_hash_sha256_BYTES + 1];
  sodium_bin2hex(hex, sizeof hex, digest, sizeof digest);
  return hex;
}

EventRow config_row(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  if (in) bytes << in.rdbuf();
  if (!in || in.bad())
    throw EventLogError("event log: cannot read the configuration " + path + " to hash it: " + std::strerror(errno));
  EventRow r;
  r.kind = "config";
  r.subject = sha256_hex(bytes.str());
  r.detail = path;
  r.code = static_cast<std::int64_t>(bytes.str().size());
  r.utc_ns = utc_now_ns();
  return r;
}

EventRow settings_row(const std::string& settings_text, std::size_t count) {
  EventRow r;
  r.kind = "settings";
  r.subject = sha256_hex(settings_text);
  r.detail = std::to_string(count) + " settings as read (ema-controller --check-config)";
  r.code = static_cast<std::int64_t>(count);
  r.utc_ns = utc_now_ns();
  return r;
}

EventRow start_row(const std::string& hal, const std::string& scenario_name) {
  EventRow r;
  r.kind = "start";
  r.subject = hal;
  r.detail = scenario_name;
  r.utc_ns = utc_now_ns();
  return r;
}

EventRow stop_row(std::int64_t t_ns, int exit_status, const std::string& verdict, const std::string& reason) {
  EventRow r;
  r.kind = "stop";
  r.subject = verdict;
  r.detail = reason;
  r.code = exit_status;
  r.t_ns = t_ns;
  r.utc_ns = utc_now_ns();
  return r;
}

}  // namespace ema::firmware
