// The time window of an injected fault in simulation: active from from_s on, up to (not including)
// until_s. A window with until_s = inf is the fault "from then on" for ever, which is what every
// *_after_s scenario key injects; a finite until_s lets the fault clear, so that the operator can reset.
#pragma once

namespace ema::sim {

/// Whether a fault injected over [from_s, until_s) is active at t_s [s].
constexpr bool fault_active(double t_s, double from_s, double until_s) { return t_s >= from_s && t_s < until_s; }

}  // namespace ema::sim
