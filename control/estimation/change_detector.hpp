// Detection of a step in the flow (eq. 30 halves it) from the filter's innovations: a two-sided CUSUM
// per axis on the normalised innovation z = residual / sqrt(variance) of every frame offered.
//
//   g+ <- max(0, g+ + z - k),   g- <- max(0, g- - z - k),   alarm when g+ or g- exceeds h
//
// On a consistent filter z is white N(0, 1). With k = 0.5 and h = 10 Siegmund's approximation gives the
// one-sided run length between false alarms as (exp(2 k b) - 2 k b - 1) / (2 k^2), b = h + 1.166:
// (exp(11.17) - 12.2) / 0.5 = 1.4e5 frames, 7e4 for the two sides, about 12 minutes at 100 Hz per axis.
// A sustained bias of d sigma is detected after about h / (d - k) frames: 4 frames at d = 3, 13 at
// d = 1.3. z is clipped to +-kClip (3.29, the 99.9 % two-sided point of N(0, 1)) so that a single
// outlier adds at most 2.8 and four are needed in a row: a wild frame is the gate's business, not a
// change. The change time is estimated, as CUSUM does, by the first frame of the run that raised the
// alarming sum from 0.
//
// Calling context: called from add_measurement() on the real-time thread; allocation-free.
#pragma once

#include "control/types.hpp"

#include <algorithm>
#include <array>
#include <cstdint>

namespace ema::control::estimation {

class FlowChangeDetector {
 public:
  static constexpr double kDrift = 0.5;       ///< [sigma] k: half the smallest bias worth detecting
  static constexpr double kThreshold = 10.0;  ///< [sigma] h
  static constexpr double kClip = 3.29;       ///< [sigma] largest |z| one frame contributes

  /// Adds the frame stamped t_ns with normalised innovation z on axis a. Returns true on an alarm; the
  /// change time is then change_ns().
  bool add(int a, double z, std::int64_t t_ns) {
    const auto i = static_cast<std::size_t>(a);
    const double zc = std::clamp(z, -kClip, kClip);
    Side* sides[2] = {&hi_[i], &lo_[i]};
    const double steps[2] = {zc - kDrift, -zc - kDrift};
    bool alarm = false;
    for (int s = 0; s < 2; ++s) {
      Side& side = *sides[s];
      if (side.g == 0.0) side.start_ns = t_ns;
      side.g = std::max(0.0, side.g + steps[s]);
      if (side.g > kThreshold) {
        change_ns_ = alarm ? std::min(change_ns_, side.start_ns) : side.start_ns;
        alarm = true;
      }
    }
    return alarm;
  }

  /// [ns] The estimated change time of the last alarm.
  std::int64_t change_ns() const { return change_ns_; }

  /// Clears every sum (at reset, and after the filter has re-opened its flow for an alarm).
  void clear() {
    hi_.fill(Side{});
    lo_.fill(Side{});
  }

 private:
  struct Side {
    double g = 0.0;             ///< [sigma] the sum
    std::int64_t start_ns = 0;  ///< timestamp of the frame that raised g from 0
  };
  std::array<Side, kMaxAxes> hi_{}, lo_{};
  std::int64_t change_ns_ = 0;
};

}  // namespace ema::control::estimation
