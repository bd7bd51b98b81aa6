#include "firmware/telemetry/telemetry_publisher.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <random>

namespace ema::firmware {
namespace {

namespace tlm = drivers::telemetry;

constexpr std::int64_t kRateWindowNs = 1'000'000'000;   // the tracker rate is counted over 1 s of loop time
constexpr std::int64_t kTimingReadNs = 500'000'000;     // percentiles are O(bins): read them twice a second
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double us(std::int64_t ns) { return static_cast<double>(ns) / 1e3; }

template <class V>
void copy_axes(std::array<double, tlm::kMaxAxes>& out, const V& v, int axes) {
  for (int k = 0; k < axes; ++k) out[static_cast<std::size_t>(k)] = v[k];
}

}  // namespace

TelemetryStream::TelemetryStream(const ControllerConfig& cfg, std::uint32_t session)
    : cfg_(cfg),
      session_(session),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / cfg.telemetry.rate_hz))),
      tracker_rate_hz_(kNaN) {
  coil_node_index_.fill(-1);
  if (!cfg.can.present) return;
  const auto& link = cfg.can.link;
  for (std::size_t j = 0; j < link.coils.size() && j < coil_node_index_.size(); ++j) {
    const auto it = std::find(link.node_ids.begin(), link.node_ids.end(), link.coils[j].node_id);
    if (it != link.node_ids.end()) coil_node_index_[j] = static_cast<int>(it - link.node_ids.begin());
  }
}

void TelemetryStream::update_tracker_rate(const hal::TelemetryRecord& r) {
  if (first_) {
    rate_window_start_ns_ = r.t_ns;
    rate_window_measurements_ = r.measurements;
    return;
  }
  const std::int64_t span_ns = r.t_ns - rate_window_start_ns_;
  if (span_ns < kRateWindowNs) return;
  tracker_rate_hz_ = static_cast<double>(r.measurements - rate_window_measurements_) / control::to_seconds(span_ns);
  rate_window_start_ns_ = r.t_ns;
  rate_window_measurements_ = r.measurements;
}

tlm::TelemetrySample TelemetryStream::make_sample(const hal::TelemetryRecord& r, std::uint64_t ring_dropped,
                                                  const std::optional<rt::TimingSnapshot>& timing,
                                                  std::uint64_t send_failed) {
  tlm::TelemetrySample s;
  s.axes = static_cast<std::uint8_t>(std::clamp(r.axes, 1, tlm::kMaxAxes));
  s.coils = static_cast<std::uint8_t>(std::clamp(r.coils, 1, tlm::kMaxCoils));
  s.state = std::min(r.state, tlm::kMaxState);
  s.limited_by = r.limited_by & 3U;
  s.flags = static_cast<std::uint8_t>((r.saturated ? tlm::kFlagSaturated : 0) | (r.authority_ok ? tlm::kFlagAuthorityOk : 0) |
                                      (r.estimator_starved ? tlm::kFlagEstimatorStarved : 0) |
                                      (r.estimator_diverged ? tlm::kFlagEstimatorDiverged : 0));
  s.arm_blockers = r.arm_blockers & 0x0FU;
  s.fault_flags = r.fault_flags;
  const int n = s.axes;
  copy_axes(s.y_m, r.y_m, n);
  copy_axes(s.yd_m, r.yd_m, n);
  copy_axes(s.e_m, r.e_m, n);
  copy_axes(s.u_tpm, r.u_tpm, n);
  copy_axes(s.uraw_tpm, r.uraw_tpm, n);
  copy_axes(s.vhat_mps, r.vhat_mps, n);
  copy_axes(s.vfhat_mps, r.vfhat_mps, n);
  copy_axes(s.workspace_min_m, cfg_.supervisor.workspace_min_m, n);
  copy_axes(s.workspace_max_m, cfg_.supervisor.workspace_max_m, n);
  s.gradient_cap_tpm = cfg_.gradient_cap_tpm;
  s.tracker_rate_hz = tracker_rate_hz_;
  s.tracker_latency_s = r.tracker_latency_s;
  s.estimator_age_s = r.estimator_age_s;
  s.estimator_sigma_m = r.estimator_sigma_m;
  s.estimator_nis = r.estimator_nis;
  if (timing) {
    s.wake_p50_us = us(timing->wake_latency.p50_ns);
    s.wake_p99_us = us(timing->wake_latency.p99_ns);
    s.wake_max_us = us(timing->wake_latency.max_ns);
    s.compute_p50_us = us(timing->compute.p50_ns);
    s.compute_p99_us = us(timing->compute.p99_ns);
    s.compute_max_us = us(timing->compute.max_ns);
    s.loop_overruns = timing->overruns;
  } else {
    s.wake_p50_us = s.wake_p99_us = s.wake_max_us = kNaN;
    s.compute_p50_us = s.compute_p99_us = s.compute_max_us = kNaN;
  }
  s.loop_cycles = timing ? timing->cycles : records_;
  s.ring_dropped = ring_dropped;
  s.send_failed = send_failed;
  for (int j = 0; j < s.coils; ++j) {
    const auto i = static_cast<std::size_t>(j);
    s.current_a[i] = r.current_a[j];
    s.current_limit_a[i] = j < cfg_.current_limit_a.size() ? cfg_.current_limit_a[j] : kNaN;
    const int node = coil_node_index_[i];
    s.temperature_c[i] = node >= 0 && node < r.driver_nodes ? static_cast<double>(r.node_temperature_c[static_cast<std::size_t>(node)]) : kNaN;
  }
  return s;
}

TelemetryPublisher::CreateResult TelemetryPublisher::create(const ControllerConfig& cfg, LoopTimingReader timing) {
  auto r = tlm::TelemetrySender::create(cfg.telemetry.destination, cfg.telemetry.port);
  if (!r.sender) return {nullptr, r.error};
  // A session number of this start: the monitor tells a restarted controller from a gap in the stream.
  std::random_device rd;
  const std::uint32_t session = rd();
  return {std::unique_ptr<TelemetryPublisher>(new TelemetryPublisher(cfg, std::move(r.sender), std::move(timing), session)),
          {}};
}

TelemetryPublisher::TelemetryPublisher(const ControllerConfig& cfg, std::unique_ptr<tlm::TelemetrySender> sender,
                                       LoopTimingReader timing, std::uint32_t session)
    : cfg_(cfg), sender_(std::move(sender)), timing_(std::move(timing)), stream_(cfg, session) {}

void TelemetryPublisher::publish(const hal::TelemetryRecord& r, std::uint64_t ring_dropped) {
  if (stream_.sample_due(r.t_ns) && timing_ && (!timing_cache_ || r.t_ns - timing_read_ns_ >= kTimingReadNs)) {
    timing_cache_ = timing_();
    timing_read_ns_ = r.t_ns;
  }
  stream_.on_record(r, ring_dropped, timing_cache_, counters_.dropped,
                    [this](std::span<const std::uint8_t> bytes, bool event) {
                      if (sender_->send(bytes)) {
                        ++(event ? counters_.events : counters_.samples);
                        return;
                      }
                      const auto& c = sender_->counters();
                      counters_.unreachable = c.refused;
                      counters_.dropped = c.would_block + c.errors;
                    });
}

std::string TelemetryPublisher::summary_line() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "telemetry               %s:%u at %.4g Hz: %llu samples and %llu events sent, %llu dropped (socket "
                "buffer full), %llu refused (nobody listening)\n",
                cfg_.telemetry.destination.c_str(), static_cast<unsigned>(cfg_.telemetry.port), cfg_.telemetry.rate_hz,
                static_cast<unsigned long long>(counters_.samples), static_cast<unsigned long long>(counters_.events),
                static_cast<unsigned long long>(counters_.dropped),
                static_cast<unsigned long long>(counters_.unreachable));
  return buf;
}

}  // namespace ema::firmware
