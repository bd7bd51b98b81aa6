// One coil energized alone, as emactl coil-test and wiring-check do it: ramp to the test current less
// one step (the energizer's step_a, at most half the current), settle, step to the test current (the
// step whose response is reported), hold, zero. Every
// channel's STATUS frames are sampled; while the step holds, another channel above the noise threshold,
// the configured channel at the wrong sign, or any channel beyond its limit fails at once (zero current
// from the next cycle).
#pragma once

#include "tools/emactl/energizer.hpp"
#include "tools/emactl/step_response.hpp"
#include "tools/emactl/wiring.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ema::tools::emactl {

struct CoilProbeResult {
  int coil = 0;
  double current_a = 0.0;          ///< [A] test current (after the limits)
  CoilObservation observation;     ///< steady currents of every channel heard during the hold
  StepResponse step;               ///< of the channel that followed (the configured one when none did)
  std::optional<ChannelId> stepped;  ///< the channel whose response is in step
  double temperature_rise_c = 0.0;   ///< [degC] of the configured channel, end of hold - before
  bool failed_check = false;
  bool safety_stop = false;        ///< the energizer stopped (signal, another controller, emergency, ...)
  std::string failure;             ///< the check that failed, with its figures
};

struct CoilProbeTiming {
  double settle_s = 0.3;   ///< [s] one step below the test current, before the step
  double hold_s = 1.0;     ///< [s] at the test current
  double rest_s = 0.3;     ///< [s] at zero after the coil
};

/// Energizes coil alone at current_a (signed; clamped by the energizer). The energizer must be started.
CoilProbeResult probe_coil(Energizer& e, BusSession& bus, const drivers::can::CanLinkConfig& link, int coil,
                           double current_a, const CoilProbeTiming& timing, const WiringTolerance& tol = {});

}  // namespace ema::tools::emactl
