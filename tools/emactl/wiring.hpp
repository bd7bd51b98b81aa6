// The wiring diagnosis of emactl wiring-check: which (node, channel) followed each coil's setpoint, with
// which sign, against the configured map; names swapped channels, inverted polarity and dead channels.
// Pure; allocates (a tool, not the loop).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ema::tools::emactl {

struct ChannelId {
  std::uint8_t node_id = 0;
  std::uint8_t channel = 0;
  bool operator==(const ChannelId&) const = default;
};

/// Steady current a channel reported while one coil was energized.
struct ChannelReading {
  ChannelId where;
  double current_a = 0.0;  ///< [A] mean over the hold
};

/// What the bus showed while coil `coil` was energized at setpoint_a.
struct CoilObservation {
  int coil = 0;
  double setpoint_a = 0.0;              ///< [A]
  std::vector<ChannelReading> channels; ///< every channel heard during the hold
};

enum class WiringVerdict { kOk, kInverted, kDead, kSwapped, kMoved, kCrosstalk };
const char* to_string(WiringVerdict v);

struct CoilDiagnosis {
  int coil = 0;
  ChannelId configured;
  std::optional<ChannelId> observed;  ///< the channel that followed the setpoint (none: dead)
  double sign = 0.0;                  ///< +1 or -1 of the follower's current against the setpoint
  double ratio = 0.0;                 ///< follower's current / setpoint
  WiringVerdict verdict = WiringVerdict::kOk;
  int swapped_with = -1;              ///< kSwapped: the other coil of the pair
  std::vector<ChannelReading> others; ///< channels other than the follower above the noise threshold
  std::string text;                   ///< one line for the engineer
};

/// Tolerances of the diagnosis.
struct WiringTolerance {
  double follow_share = 0.5;     ///< [1] |current| >= this x |setpoint|: the channel follows the setpoint
  double noise_share = 0.1;      ///< [1] |current| >= this x |setpoint| (or noise_a) on another channel: cross-talk
  double noise_a = 0.03;         ///< [A] 3 counts of the default 0.01 A scale: the status quantization, with margin
  double gain_share = 0.2;       ///< [1] the follower's |ratio| must be within 1 +- this to pass
};

/// Diagnoses every observed coil against configured[coil].
std::vector<CoilDiagnosis> diagnose_wiring(const std::vector<CoilObservation>& observed,
                                           const std::vector<ChannelId>& configured, const WiringTolerance& tol = {});

}  // namespace ema::tools::emactl
