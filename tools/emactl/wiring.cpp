#include "tools/emactl/wiring.hpp"

#include <cmath>
#include <cstdio>

namespace ema::tools::emactl {

const char* to_string(WiringVerdict v) {
  switch (v) {
    case WiringVerdict::kOk: return "ok";
    case WiringVerdict::kInverted: return "inverted";
    case WiringVerdict::kDead: return "dead";
    case WiringVerdict::kSwapped: return "swapped";
    case WiringVerdict::kMoved: return "moved";
    case WiringVerdict::kCrosstalk: return "crosstalk";
  }
  return "?";
}

namespace {

std::string name(const ChannelId& c) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "node %u ch %u", static_cast<unsigned>(c.node_id), static_cast<unsigned>(c.channel));
  return buf;
}

CoilDiagnosis classify(const CoilObservation& o, const ChannelId& configured, const WiringTolerance& tol) {
  CoilDiagnosis d;
  d.coil = o.coil;
  d.configured = configured;
  const double set = o.setpoint_a;
  // The follower: the channel with the largest |current| at or beyond follow_share of the setpoint.
  const ChannelReading* best = nullptr;
  for (const ChannelReading& r : o.channels)
    if (std::abs(r.current_a) >= tol.follow_share * std::abs(set) && (!best || std::abs(r.current_a) > std::abs(best->current_a)))
      best = &r;
  const double noise = std::max(tol.noise_a, tol.noise_share * std::abs(set));
  for (const ChannelReading& r : o.channels)
    if (&r != best && std::abs(r.current_a) >= noise) d.others.push_back(r);
  if (!best) {
    d.verdict = WiringVerdict::kDead;
    return d;
  }
  d.observed = best->where;
  d.ratio = best->current_a / set;
  d.sign = d.ratio >= 0 ? 1.0 : -1.0;
  if (!(best->where == configured)) d.verdict = WiringVerdict::kMoved;
  else if (d.sign < 0) d.verdict = WiringVerdict::kInverted;
  else if (!d.others.empty() || std::abs(d.ratio - 1.0) > tol.gain_share) d.verdict = WiringVerdict::kCrosstalk;
  return d;
}

}  // namespace

std::vector<CoilDiagnosis> diagnose_wiring(const std::vector<CoilObservation>& observed,
                                           const std::vector<ChannelId>& configured, const WiringTolerance& tol) {
  std::vector<CoilDiagnosis> out;
  for (const CoilObservation& o : observed) out.push_back(classify(o, configured[static_cast<std::size_t>(o.coil)], tol));
  // Two coils each followed by the other's configured channel are a swapped pair.
  for (CoilDiagnosis& a : out) {
    if (a.verdict != WiringVerdict::kMoved) continue;
    for (const CoilDiagnosis& b : out)
      if (b.coil != a.coil && b.observed && a.observed && *a.observed == b.configured && *b.observed == a.configured)
        a.verdict = WiringVerdict::kSwapped, a.swapped_with = b.coil;
  }
  for (CoilDiagnosis& d : out) {
    char buf[256];
    const std::string cfg = name(d.configured);
    switch (d.verdict) {
      case WiringVerdict::kOk:
        std::snprintf(buf, sizeof buf, "coil %d: ok, %s follows at %.2f x the setpoint", d.coil, cfg.c_str(), d.ratio);
        break;
      case WiringVerdict::kInverted:
        std::snprintf(buf, sizeof buf, "coil %d: inverted polarity, %s follows at %.2f x the setpoint", d.coil,
                      cfg.c_str(), d.ratio);
        break;
      case WiringVerdict::kDead:
        std::snprintf(buf, sizeof buf, "coil %d: dead channel, %s (and every other channel) stayed below %.0f %% of the setpoint",
                      d.coil, cfg.c_str(), 100.0 * tol.follow_share);
        break;
      case WiringVerdict::kSwapped:
        std::snprintf(buf, sizeof buf, "coil %d: swapped with coil %d, its setpoint drives %s (configured %s)", d.coil,
                      d.swapped_with, name(*d.observed).c_str(), cfg.c_str());
        break;
      case WiringVerdict::kMoved:
        std::snprintf(buf, sizeof buf, "coil %d: its setpoint drives %s, configured %s", d.coil,
                      name(*d.observed).c_str(), cfg.c_str());
        break;
      case WiringVerdict::kCrosstalk:
        std::snprintf(buf, sizeof buf, "coil %d: %s follows at %.2f x the setpoint, %zu other channel(s) moved too",
                      d.coil, cfg.c_str(), d.ratio, d.others.size());
        break;
    }
    d.text = buf;
  }
  return out;
}

}  // namespace ema::tools::emactl
