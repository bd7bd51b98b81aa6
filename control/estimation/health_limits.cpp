#include "control/estimation/health_limits.hpp"

#include "control/estimation/ekf_state_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace ema::control::estimation {

namespace {
constexpr double kNsPerS = 1e9;

/// P(chi-square with k degrees of freedom > x), k = 1..3, in closed form.
double chi_square_tail(int k, double x) {
  if (x <= 0.0) return 1.0;
  const double r = std::sqrt(0.5 * x);
  switch (k) {
    case 1: return std::erfc(r);
    case 2: return std::exp(-0.5 * x);
    default: return std::erfc(r) + std::sqrt(2.0 * x / std::numbers::pi) * std::exp(-0.5 * x);
  }
}
}  // namespace

double prior_position_sigma_m(const EstimatorConfig& cfg, double span_s) {
  // The filter itself, so the figure follows its model and priors exactly. Its own limits do not matter
  // here; give it ones that validate.
  EstimatorConfig c = cfg;
  c.history_capacity = kMaxHistory;
  EkfStateEstimator ekf(c);
  PositionMeasurement first;
  first.timestamp_ns = 0;
  ekf.reset(first);
  const auto step_ns = static_cast<std::int64_t>(std::llround(kNsPerS / c.loop_rate_hz));
  const auto end_ns = static_cast<std::int64_t>(std::llround(span_s * kNsPerS));
  double peak = 0.0;
  for (std::int64_t t = step_ns; t < end_ns + step_ns; t += step_ns) {
    ekf.propagate(std::min(t, end_ns), AxisVector::Zero());
    peak = std::max(peak, ekf.health().position_sigma_m.head(c.axes).maxCoeff());
  }
  return peak;
}

HealthLimits derive_health_limits(const EstimatorConfig& cfg) {
  const double period_s = 1.0 / cfg.measurement_rate_hz;
  const double latency_s = cfg.max_latency_s;
  HealthLimits h;
  h.history_capacity =
      std::min(kMaxHistory, static_cast<int>(std::ceil((latency_s + 2.0 * period_s) * cfg.loop_rate_hz)) + 4);
  h.starvation_s = 3.0 * period_s + latency_s;
  h.prior_spread_m = prior_position_sigma_m(cfg, period_s + latency_s);
  h.max_position_sigma_m = std::max(kDefaultMaxPositionSigmaM, 2.0 * h.prior_spread_m);
  return h;
}

double outlier_probability(const EstimatorConfig& cfg, double actual_sigma_m) {
  // NIS = nu' S^-1 nu with S ~ sigma_told^2 I while nu ~ N(0, sigma_actual^2 I): NIS = (a/t)^2 chi2_k,
  // so it exceeds the gate g when chi2_k > g (t/a)^2.
  const double ratio = cfg.measurement_sigma_m / actual_sigma_m;
  return chi_square_tail(cfg.axes, cfg.effective_gate_nis() * ratio * ratio);
}

double expected_time_to_false_divergence_s(const EstimatorConfig& cfg, double rate_hz, double p) {
  if (p <= 0.0) return std::numeric_limits<double>::infinity();
  // Expected number of Bernoulli(p) trials until n successes in a row: (1 - p^n) / ((1 - p) p^n).
  const double n = cfg.max_consecutive_outliers;
  const double pn = std::pow(p, n);
  const double frames = p >= 1.0 ? n : (1.0 - pn) / ((1.0 - p) * pn);
  return frames / rate_hz;
}

}  // namespace ema::control::estimation
