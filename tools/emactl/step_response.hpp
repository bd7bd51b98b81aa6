// Step-response figures of a driver's current loop from the STATUS frames of one channel: rise time
// (10 % to 90 % of the step), overshoot and steady error. Pure; allocates (a tool, not the loop).
#pragma once

#include <optional>
#include <vector>

namespace ema::tools::emactl {

struct CurrentSample {
  double t_s = 0.0;        ///< [s] reception time, from the step's command
  double current_a = 0.0;  ///< [A] measured current the STATUS frame reports
};

struct StepResponse {
  std::optional<double> rise_time_s;  ///< [s] 10 % to 90 %, interpolated between samples; none if never reached
  double overshoot = 0.0;             ///< [1] largest excursion beyond the final value, over the step size
  double steady_error_a = 0.0;        ///< [A] final value (mean of the last samples) - setpoint
  double final_a = 0.0;               ///< [A] mean of the samples in the last quarter of the window
  int samples = 0;
  /// [s] the rise time cannot be resolved below the spacing of the samples (the status period)
  double resolution_s = 0.0;
};

/// Figures of a step from from_a to to_a commanded at t = 0, from samples after it (t >= 0, in time
/// order). The final value is the mean of the samples of the last quarter of the window.
StepResponse step_response(const std::vector<CurrentSample>& samples, double from_a, double to_a);

}  // namespace ema::tools::emactl
