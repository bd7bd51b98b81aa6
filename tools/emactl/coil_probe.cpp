#include "tools/emactl/coil_probe.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>

namespace ema::tools::emactl {

using namespace drivers::can;

namespace {

struct Sample {
  ChannelId where;
  double t_s, current_a;
  int temperature_c;
};

std::string channel_name(const ChannelId& c) {
  return "node " + std::to_string(c.node_id) + " ch " + std::to_string(c.channel);
}

}  // namespace

CoilProbeResult probe_coil(Energizer& e, BusSession& bus, const CanLinkConfig& link, int coil, double current_a,
                           const CoilProbeTiming& timing, const WiringTolerance& tol) {
  CoilProbeResult r;
  r.coil = coil;
  const double lim = e.coil_limit_a(coil);
  r.current_a = std::clamp(current_a, -lim, lim);
  const ChannelId configured{link.coils[static_cast<std::size_t>(coil)].node_id,
                             link.coils[static_cast<std::size_t>(coil)].channel};
  std::vector<Sample> samples;
  bool sampling = false;
  double step_t0 = 0.0;
  e.set_frame_hook([&](const Frame& f, double t_s) {
    if (!sampling || classify(f.id).kind != MessageKind::kStatus) return;
    const Decoded<Status> d = decode_status(f);
    if (!d.ok()) return;
    samples.push_back({{d.message.node_id, d.message.channel}, t_s - step_t0,
                       counts_to_current(d.message.current_counts, link.current_scale_a_per_count),
                       d.message.temperature_c});
  });
  // Temperature before: the configured channel's newest status.
  double temp_before = std::numeric_limits<double>::quiet_NaN();
  if (auto n = bus.view().nodes().find(configured.node_id); n != bus.view().nodes().end())
    if (auto ch = n->second.channels.find(configured.channel); ch != n->second.channels.end())
      temp_before = ch->second.temperature_c;

  control::CoilVector target = control::CoilVector::Zero(static_cast<int>(link.coils.size()));
  // The reported step: as large as the energizer applies at once (step_a), at most half the current, so
  // that the STATUS frames' current quantization (one count) is a small share of it.
  const double step_a = std::copysign(std::min(e.limits().step_a, 0.5 * std::abs(r.current_a)), r.current_a);
  const double base_a = r.current_a - step_a;
  target[coil] = base_a;
  HoldOutcome h = e.hold(target, timing.settle_s);
  // Checks while the step holds, from half the hold on (the current loop has settled by then; a loop
  // slower than that shows as a failed gain).
  const double noise_a = std::max(tol.noise_a, tol.noise_share * std::abs(r.current_a));
  auto check = [&]() -> std::optional<std::string> {
    const double t = bus.now_s() - step_t0;
    for (const Sample& s : samples) {
      char buf[256];
      const double limit_a = 1.2 * lim + tol.noise_a;
      if (std::abs(s.current_a) > limit_a) {
        std::snprintf(buf, sizeof buf, "current limit: %s measured %.3f A, above 1.2 x the %.3f A limit",
                      channel_name(s.where).c_str(), s.current_a, lim);
        return std::string(buf);
      }
      if (t < 0.5 * timing.hold_s || s.t_s < 0.5 * timing.hold_s) continue;
      if (!(s.where == configured) && std::abs(s.current_a) >= noise_a) {
        std::snprintf(buf, sizeof buf, "only %s may follow coil %d: %s measured %.3f A (threshold %.3f A, setpoint %.3f A)",
                      channel_name(configured).c_str(), coil, channel_name(s.where).c_str(), s.current_a, noise_a,
                      r.current_a);
        return std::string(buf);
      }
      if (s.where == configured && std::abs(s.current_a) < tol.follow_share * std::abs(r.current_a)) {
        std::snprintf(buf, sizeof buf, "follow: %s measured %.3f A for a setpoint of %.3f A (at least %.0f %% expected)",
                      channel_name(s.where).c_str(), s.current_a, r.current_a, 100.0 * tol.follow_share);
        return std::string(buf);
      }
      if (s.where == configured && s.current_a * r.current_a < 0 && std::abs(s.current_a) >= noise_a) {
        std::snprintf(buf, sizeof buf, "sign: %s measured %.3f A for a setpoint of %.3f A", channel_name(s.where).c_str(),
                      s.current_a, r.current_a);
        return std::string(buf);
      }
    }
    return std::nullopt;
  };
  if (h.ok) {
    step_t0 = bus.now_s();
    sampling = true;
    target[coil] = r.current_a;
    h = e.hold(target, timing.hold_s, check);
    sampling = false;
  }
  r.failed_check = !h.ok;
  r.safety_stop = h.safety;
  r.failure = h.failure;
  e.hold(control::CoilVector::Zero(target.size()), timing.rest_s);
  e.set_frame_hook({});

  // Steady currents: the mean of each channel's samples in the second half of the hold (or of all
  // samples when a failed check ended it earlier).
  const double t_last = samples.empty() ? 0.0 : samples.back().t_s;
  const double from = r.failed_check ? 0.0 : 0.5 * timing.hold_s;
  std::map<std::pair<int, int>, std::pair<double, int>> sums;
  for (const Sample& s : samples)
    if (s.t_s >= std::min(from, t_last)) {
      auto& [sum, n] = sums[{s.where.node_id, s.where.channel}];
      sum += s.current_a;
      ++n;
    }
  r.observation.coil = coil;
  r.observation.setpoint_a = r.current_a;
  for (const auto& [k, v] : sums)
    r.observation.channels.push_back({{static_cast<std::uint8_t>(k.first), static_cast<std::uint8_t>(k.second)},
                                      v.first / v.second});
  // The step response of the channel that carried the most current (the configured one when none did).
  ChannelId follower = configured;
  double best = 0.0;
  for (const ChannelReading& c : r.observation.channels)
    if (std::abs(c.current_a) > best) best = std::abs(c.current_a), follower = c.where;
  r.stepped = follower;
  std::vector<CurrentSample> trace;
  double temp_after = temp_before;
  for (const Sample& s : samples) {
    if (s.where == follower) trace.push_back({s.t_s, s.current_a});
    if (s.where == configured) temp_after = s.temperature_c;
  }
  const double sign = best > 0 && !trace.empty() && trace.back().current_a * r.current_a < 0 ? -1.0 : 1.0;
  r.step = step_response(trace, sign * base_a, sign * r.current_a);
  r.temperature_rise_c = std::isfinite(temp_before) ? temp_after - temp_before : 0.0;
  return r;
}

}  // namespace ema::tools::emactl
