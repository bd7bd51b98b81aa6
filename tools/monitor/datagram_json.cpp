#include "tools/monitor/datagram_json.hpp"

#include "firmware/supervisor.hpp"

#include <cmath>
#include <cstdio>

namespace ema::monitor {
namespace {

namespace tlm = drivers::telemetry;

/// Appends "key":value pieces; numbers in the shortest form that reads back the same, NaN as null.
class Json {
 public:
  Json& num(const char* key, double v) {
    sep(key);
    if (!std::isfinite(v)) {
      out_ += "null";
      return *this;
    }
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    out_ += b;
    return *this;
  }
  Json& uint(const char* key, unsigned long long v) {
    sep(key);
    out_ += std::to_string(v);
    return *this;
  }
  Json& str(const char* key, const std::string& v) {
    sep(key);
    out_ += '"';
    for (const char ch : v) {
      if (ch == '"' || ch == '\\') out_ += '\\';
      out_ += ch;
    }
    out_ += '"';
    return *this;
  }
  Json& boolean(const char* key, bool v) {
    sep(key);
    out_ += v ? "true" : "false";
    return *this;
  }
  template <std::size_t N>
  Json& arr(const char* key, const std::array<double, N>& a, int n) {
    sep(key);
    out_ += '[';
    for (int i = 0; i < n; ++i) {
      if (i) out_ += ',';
      const double v = a[static_cast<std::size_t>(i)];
      if (std::isfinite(v)) {
        char b[32];
        std::snprintf(b, sizeof b, "%.17g", v);
        out_ += b;
      } else {
        out_ += "null";
      }
    }
    out_ += ']';
    return *this;
  }
  std::string done() { return out_ + "}"; }

 private:
  void sep(const char* key) {
    out_ += out_.size() > 1 ? ",\"" : "\"";
    out_ += key;
    out_ += "\":";
  }
  std::string out_ = "{";
};

std::string fault_names(std::uint32_t bits) {
  char buf[256];
  return firmware::describe_faults(bits, buf, sizeof buf);
}

const char* event_name(tlm::EventType t) {
  switch (t) {
    case tlm::EventType::kStateChange: return "state";
    case tlm::EventType::kFault: return "fault";
    case tlm::EventType::kReset: return "reset";
  }
  return "?";
}

}  // namespace

std::string state_name(unsigned state) {
  static const char* const names[] = {"boot", "waiting for drivers", "idle", "tracking", "hold", "fault", "shutdown"};
  return state < 7 ? names[state] : "state " + std::to_string(state);
}

std::string to_json(const tlm::Decoded& d) {
  Json j;
  j.str("type", d.header.kind == tlm::Kind::kSample ? "sample" : "event")
      .uint("session", d.header.session)
      .uint("seq", d.header.sequence)
      .num("t_s", static_cast<double>(d.header.t_ns) / 1e9);
  if (d.header.kind == tlm::Kind::kEvent) {
    const tlm::TelemetryEvent& e = d.event;
    return j.str("event", event_name(e.type))
        .str("from", e.from_state == 255 ? "start" : state_name(e.from_state))
        .str("to", state_name(e.to_state))
        .uint("faults", e.fault_flags)
        .str("fault_names", fault_names(e.fault_flags))
        .uint("new_faults", e.new_faults)
        .str("new_fault_names", fault_names(e.new_faults))
        .done();
  }
  const tlm::TelemetrySample& s = d.sample;
  const int n = s.axes, c = s.coils;
  return j.uint("axes", s.axes)
      .uint("coils", s.coils)
      .uint("state", s.state)
      .str("state_name", state_name(s.state))
      .uint("faults", s.fault_flags)
      .str("fault_names", fault_names(s.fault_flags))
      .uint("arm_blockers", s.arm_blockers)
      .boolean("saturated", (s.flags & tlm::kFlagSaturated) != 0)
      .boolean("authority_ok", (s.flags & tlm::kFlagAuthorityOk) != 0)
      .boolean("cap_limited", (s.limited_by & 1U) != 0)
      .boolean("current_limited", (s.limited_by & 2U) != 0)
      .boolean("estimator_starved", (s.flags & tlm::kFlagEstimatorStarved) != 0)
      .boolean("estimator_diverged", (s.flags & tlm::kFlagEstimatorDiverged) != 0)
      .arr("y_m", s.y_m, n)
      .arr("yd_m", s.yd_m, n)
      .arr("e_m", s.e_m, n)
      .arr("u_tpm", s.u_tpm, n)
      .arr("uraw_tpm", s.uraw_tpm, n)
      .arr("vhat_mps", s.vhat_mps, n)
      .arr("vfhat_mps", s.vfhat_mps, n)
      .arr("workspace_min_m", s.workspace_min_m, n)
      .arr("workspace_max_m", s.workspace_max_m, n)
      .num("cap_tpm", s.gradient_cap_tpm)
      .num("tracker_rate_hz", s.tracker_rate_hz)
      .num("tracker_latency_s", s.tracker_latency_s)
      .num("estimator_age_s", s.estimator_age_s)
      .num("estimator_sigma_m", s.estimator_sigma_m)
      .num("estimator_nis", s.estimator_nis)
      .num("wake_p50_us", s.wake_p50_us)
      .num("wake_p99_us", s.wake_p99_us)
      .num("wake_max_us", s.wake_max_us)
      .num("compute_p50_us", s.compute_p50_us)
      .num("compute_p99_us", s.compute_p99_us)
      .num("compute_max_us", s.compute_max_us)
      .uint("loop_cycles", s.loop_cycles)
      .uint("loop_overruns", s.loop_overruns)
      .uint("ring_dropped", s.ring_dropped)
      .uint("send_failed", s.send_failed)
      .arr("current_a", s.current_a, c)
      .arr("current_limit_a", s.current_limit_a, c)
      .arr("temperature_c", s.temperature_c, c)
      .done();
}

std::string status_json(const StreamCounters& c, bool receiving, double silence_s, bool restarted_recently,
                        unsigned clients) {
  Json j;
  j.str("type", "status")
      .boolean("receiving", receiving)
      .num("silence_s", silence_s)
      .boolean("restarted", restarted_recently)
      .uint("datagrams", c.datagrams)
      .uint("accepted", c.accepted)
      .uint("lost", c.lost)
      .uint("stale", c.stale)
      .uint("sessions", c.sessions)
      .uint("clients", clients);
  std::uint64_t rejected = 0;
  for (int e = 1; e < tlm::kDecodeErrorCount; ++e) {
    rejected += c.rejected[static_cast<std::size_t>(e)];
    std::string key = "rejected_" + std::string(tlm::to_string(static_cast<tlm::DecodeError>(e)));
    for (char& ch : key)
      if (ch == ' ') ch = '_';
    j.uint(key.c_str(), c.rejected[static_cast<std::size_t>(e)]);
  }
  return j.uint("rejected", rejected).done();
}

}  // namespace ema::monitor
