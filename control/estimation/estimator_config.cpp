#include "control/estimation/estimator_config.hpp"

#include "control/types.hpp"

#include <array>
#include <charconv>

namespace ema::control::estimation {
namespace {

std::string format_double(double v) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

// NaN fails both comparisons, so a non-finite value is always reported.
std::optional<ConfigError> check(const char* field, double value, double min, double max) {
  if (value >= min && value <= max) return std::nullopt;
  return ConfigError{field, value, min, max};
}

}  // namespace

std::string ConfigError::message() const {
  return std::string("EstimatorConfig.") + field + " = " + format_double(value) + " is outside [" +
         format_double(min) + ", " + format_double(max) + "]";
}

double EstimatorConfig::effective_gate_nis() const {
  if (gate_nis > 0.0) return gate_nis;
  // 99.9 % points of chi-square with 1, 2, 3 degrees of freedom (one per axis).
  constexpr std::array<double, kMaxAxes> kChi2_999 = {10.828, 13.816, 16.266};
  return kChi2_999[static_cast<std::size_t>(axes - 1)];
}

std::optional<ConfigError> EstimatorConfig::validate() const {
  // Each entry: field, value, allowed range. The first violation is returned.
  const double min_history = max_latency_s * loop_rate_hz + 2.0;  // latency + 1 cycle, plus the head
  const struct {
    const char* field;
    double value, min, max;
  } rules[] = {
      {"axes", static_cast<double>(axes), 1.0, static_cast<double>(kMaxAxes)},
      {"loop_rate_hz", loop_rate_hz, 100.0, 10000.0},
      {"measurement_rate_hz", measurement_rate_hz, 1.0, loop_rate_hz},
      {"measurement_sigma_m", measurement_sigma_m, 1e-7, 1e-2},
      {"max_latency_s", max_latency_s, 0.0, 0.5},
      {"history_capacity", static_cast<double>(history_capacity), min_history,
       static_cast<double>(kMaxHistory)},
      {"heart_rate_min_hz", heart_rate_min_hz, 0.3, 4.0},
      {"heart_rate_max_hz", heart_rate_max_hz, heart_rate_min_hz, 4.0},
      {"heart_rate_hz", heart_rate_hz, heart_rate_min_hz, heart_rate_max_hz},
      // The loop must be slow against the filter's own following of the phasor (~12 rad/s by default,
      // docs/estimator.md) for its first-order analysis to hold.
      {"heart_rate_lock_s", heart_rate_lock_s, 0.2, 1e3},
      {"harmonics", static_cast<double>(harmonics), 1.0, static_cast<double>(kMaxHarmonics)},
      {"flow_axis", static_cast<double>(flow_axis), -1.0, static_cast<double>(axes - 1)},
      {"accel_noise_psd", accel_noise_psd, 0.0, 1e2},
      {"flow_mean_noise_psd", flow_mean_noise_psd, 0.0, 1e-2},
      {"flow_pulse_noise_psd", flow_pulse_noise_psd, 0.0, 1e-2},
      {"velocity_prior_sigma_mps", velocity_prior_sigma_mps, 1e-6, 1.0},
      {"flow_prior_mps", flow_prior_mps, -1.0, 1.0},
      {"flow_prior_sigma_mps", flow_prior_sigma_mps, 1e-6, 1.0},
      {"pulse_prior_sigma_mps", pulse_prior_sigma_mps, 1e-6, 1.0},
      {"starvation_periods", starvation_periods, 1.0, 100.0},
      {"gate_nis", gate_nis, 0.0, 1e3},
      {"max_consecutive_outliers", static_cast<double>(max_consecutive_outliers), 1.0, 1e3},
      {"max_position_sigma_m", max_position_sigma_m, 1e-6, 1.0},
      {"plant.a1", plant.a1, -1e6, -1e-3},  // Stokes drag must damp
      {"plant.a2", plant.a2, -1e6, 0.0},
      {"plant.a3", plant.a3, -1e6, 0.0},
      {"plant.a4", plant.a4, 0.0, 1e6},
      {"plant.a5", plant.a5, 1e-3, 1e6},
  };
  for (const auto& r : rules) {
    if (auto err = check(r.field, r.value, r.min, r.max)) return err;
  }
  return std::nullopt;
}

}  // namespace ema::control::estimation
