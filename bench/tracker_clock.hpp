// The clock the bench's tracking computer stamps its datagrams with (--tracker-clock): a second computer's
// clock, off CLOCK_MONOTONIC by an offset, running fast or slow by a drift, and set once by a step (NTP
// stepping it, an operator), as the controller's [can] position_clock = "estimated" has to fit it
// (docs/clock-sync.md). Without the option it is CLOCK_MONOTONIC itself ([can] position_clock = "same").
//
// At bench time t (ns since the bench's epoch on CLOCK_MONOTONIC) the tracker reads
//     epoch + t + offset + drift t + (t >= step_at ? step : 0),
// so the offset is the tracker's reading minus CLOCK_MONOTONIC at the bench's start, and +100 ppm gains
// 100 us a second on CLOCK_MONOTONIC. A frame's stamp is this reading at its image instant.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace ema::bench {

struct TrackerClock {
  double offset_s = 0.0;    ///< [s] the tracker's clock minus CLOCK_MONOTONIC at the bench's start
  double drift_ppm = 0.0;   ///< [ppm] how much faster the tracker's clock runs (+/-100)
  double step_at_s = std::numeric_limits<double>::infinity();  ///< [s] bench time the clock is set at
  double step_s = 0.0;      ///< [s] by how much it is set then (ahead > 0, back < 0)

  /// The largest drift the option accepts: what the controller's estimator fits (max_drift, 100 ppm).
  static constexpr double kMaxDriftPpm = 100.0;

  /// False for the bench's own CLOCK_MONOTONIC (no --tracker-clock).
  bool set() const { return offset_s != 0.0 || drift_ppm != 0.0 || step_s != 0.0; }

  /// [ns] The tracker's reading at bench time t_ns, the bench's epoch epoch_ns on CLOCK_MONOTONIC.
  std::int64_t reading_ns(std::int64_t epoch_ns, std::int64_t t_ns) const {
    const double t_s = static_cast<double>(t_ns) * 1e-9;
    const double shift_ns = offset_s * 1e9 + drift_ppm * 1e-6 * static_cast<double>(t_ns) +
                            (t_s >= step_at_s ? step_s * 1e9 : 0.0);
    return epoch_ns + t_ns + std::llround(shift_ns);
  }
};

}  // namespace ema::bench
