// A small plant simulator for the estimator tests: truth from rk4_step and a flow (a FlowProfile, a
// heartbeat of varying rate with harmonics, or the filter's own stochastic flow model), and noisy,
// delayed position measurements from a seeded std::mt19937.
#pragma once

#include "control/estimation/axis_ekf.hpp"
#include "control/flow.hpp"
#include "control/plant.hpp"
#include "control/state_estimator.hpp"
#include "control/types.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <numbers>
#include <optional>
#include <random>

namespace ema::control::estimation::testing {

/// A heartbeat whose rate drifts linearly from rate_start_hz to rate_end_hz over drift_s (then stays),
/// with a second harmonic, and a step of the whole flow by step_factor at step_s:
///   v_f(t) = v0 g(t) (1 + a1 sin(phi) + a2 sin(2 phi + phase2)),  phi' = 2 pi f(t),
/// g = 1 before step_s, step_factor after.
struct Heartbeat {
  double mean_mps = 0.003;
  double a1 = 1.15, a2 = 0.0, phase2_rad = 0.0;
  double rate_start_hz = 1.0, rate_end_hz = 1.0, drift_s = 1.0;
  double step_s = 1e9, step_factor = 1.0;

  /// [Hz] rate at t_s.
  double rate_hz(double t_s) const {
    const double r = std::min(t_s / drift_s, 1.0);
    return rate_start_hz + (rate_end_hz - rate_start_hz) * r;
  }
  /// [rad] phi(t_s) = 2 pi int_0^t f, in closed form for the linear drift.
  double phase_rad(double t_s) const {
    const double slope = (rate_end_hz - rate_start_hz) / drift_s;
    const double ramp = std::min(t_s, drift_s);
    const double turns = rate_start_hz * ramp + 0.5 * slope * ramp * ramp + rate_end_hz * (t_s - ramp);
    return 2.0 * std::numbers::pi * turns;
  }
  double velocity_mps(double t_s) const {
    const double phi = phase_rad(t_s);
    const double g = t_s >= step_s ? step_factor : 1.0;
    return mean_mps * g * (1.0 + a1 * std::sin(phi) + a2 * std::sin(2.0 * phi + phase2_rad));
  }
};

struct SimSettings {
  int axes = 1;
  std::int64_t loop_period_ns = 1'000'000;   // 1 kHz
  std::int64_t meas_period_ns = 10'000'000;  // 100 Hz
  std::int64_t latency_ns = 10'000'000;
  double sigma_m = 10e-6;
  FlowProfile flow{FlowKind::kPulsatile, 0.003, 1.15, 1.0, 12.0};
  std::optional<Heartbeat> heartbeat;  // when set, the flow instead of `flow`
  // The vector plant: the drag on each axis depends on the norm of the relative velocity over all axes
  // (docs/physics.md section 1); otherwise each axis has its own scalar drag. Deterministic flow only.
  bool vector_drag = false;
  PlantCoefficients plant = coefficients(PhysicalParams{});
  int substeps = 4;  // truth integration steps per loop cycle
  // Stochastic truth (consistency tests): the flow is m + h1 of the filter's own model, driven by
  // white noise of these densities, and a white acceleration disturbance is added.
  bool stochastic = false;
  double heart_rate_hz = 1.0;
  double q_accel = 0.0, q_mean = 0.0, q_pulse = 0.0;
};

/// Truth of one axis: the plant state and, for stochastic flow, m, h1, h2.
struct TruthAxis {
  AxisState s;
  double m = 0.0, h1 = 0.0, h2 = 0.0;
};

class PlantSim {
 public:
  PlantSim(const SimSettings& cfg, unsigned seed) : cfg_(cfg), rng_(seed) {}

  std::array<TruthAxis, kMaxAxes>& truth() { return truth_; }
  std::int64_t now_ns() const { return t_ns_; }
  double flow_mps(int axis) const {
    const auto& tr = truth_[static_cast<std::size_t>(axis)];
    return cfg_.stochastic ? tr.m + tr.h1 : profile_mps(to_seconds(t_ns_));
  }
  /// [m/s] The deterministic flow at t_s (the heartbeat when set, else the profile).
  double profile_mps(double t_s) const {
    return cfg_.heartbeat ? cfg_.heartbeat->velocity_mps(t_s) : cfg_.flow.velocity_mps(t_s);
  }
  double normal() { return gauss_(rng_); }

  /// A measurement of the truth now (noise added, stamped now); used for the first reset.
  PositionMeasurement capture() {
    PositionMeasurement m;
    m.timestamp_ns = t_ns_;
    m.sequence = seq_++;
    for (int a = 0; a < cfg_.axes; ++a) {
      m.position_m(a) = truth_[static_cast<std::size_t>(a)].s.position_m + cfg_.sigma_m * normal();
    }
    return m;
  }

  /// Advances the truth by one loop period with gradient u; captures frames on the tracker's clock.
  void step(const AxisVector& u) {
    const double h = to_seconds(cfg_.loop_period_ns) / cfg_.substeps;
    const double w = 2.0 * std::numbers::pi * cfg_.heart_rate_hz;
    for (int k = 0; k < cfg_.substeps; ++k) {
      const double t0 = to_seconds(t_ns_) + k * h;
      for (int a = 0; a < cfg_.axes; ++a) {
        TruthAxis& tr = truth_[static_cast<std::size_t>(a)];
        if (cfg_.stochastic) {
          const double h1_mid = std::cos(0.5 * w * h) * tr.h1 + std::sin(0.5 * w * h) * tr.h2;
          const double h1_end = std::cos(w * h) * tr.h1 + std::sin(w * h) * tr.h2;
          const double h2_end = -std::sin(w * h) * tr.h1 + std::cos(w * h) * tr.h2;
          tr.s = rk4_step(cfg_.plant, tr.s, u(a), tr.m + tr.h1, tr.m + h1_mid, tr.m + h1_end, h);
          tr.h1 = h1_end + std::sqrt(cfg_.q_pulse * h) * normal();
          tr.h2 = h2_end + std::sqrt(cfg_.q_pulse * h) * normal();
          tr.m += std::sqrt(cfg_.q_mean * h) * normal();
          tr.s.velocity_mps += std::sqrt(cfg_.q_accel * h) * normal();
        } else if (!cfg_.vector_drag) {
          tr.s = rk4_step(cfg_.plant, tr.s, u(a), profile_mps(t0), profile_mps(t0 + 0.5 * h),
                          profile_mps(t0 + h), h);
        }
      }
    }
    if (cfg_.vector_drag) vector_substeps(u, h);
    t_ns_ += cfg_.loop_period_ns;
    if (t_ns_ % cfg_.meas_period_ns == 0 && tracking_) in_flight_.push_back(capture());
  }

  /// [m/s^2] per axis: the vector plant's acceleration at velocities v and flow f on every axis.
  AxisVector vector_accel(const AxisVector& v, double f, const AxisVector& u) const {
    const PlantCoefficients& c = cfg_.plant;
    AxisVector w = AxisVector::Zero();
    for (int a = 0; a < cfg_.axes; ++a) w(a) = v(a) - f;
    const double r = w.norm();
    const double g = c.a1 + c.a2 * r + c.a3 * r / (1.0 + c.a4 * std::sqrt(r));
    return g * w + c.a5 * u;
  }

  /// RK4 of all axes together over the loop period in cfg_.substeps steps of h (vector drag).
  void vector_substeps(const AxisVector& u, double h) {
    AxisVector p = AxisVector::Zero(), v = AxisVector::Zero();
    for (int a = 0; a < cfg_.axes; ++a) {
      p(a) = truth_[static_cast<std::size_t>(a)].s.position_m;
      v(a) = truth_[static_cast<std::size_t>(a)].s.velocity_mps;
    }
    for (int k = 0; k < cfg_.substeps; ++k) {
      const double t0 = to_seconds(t_ns_) + k * h;
      const AxisVector k1 = vector_accel(v, profile_mps(t0), u);
      const AxisVector v2 = v + 0.5 * h * k1;
      const AxisVector k2 = vector_accel(v2, profile_mps(t0 + 0.5 * h), u);
      const AxisVector v3 = v + 0.5 * h * k2;
      const AxisVector k3 = vector_accel(v3, profile_mps(t0 + 0.5 * h), u);
      const AxisVector v4 = v + h * k3;
      const AxisVector k4 = vector_accel(v4, profile_mps(t0 + h), u);
      p += h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
      v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    for (int a = 0; a < cfg_.axes; ++a) {
      truth_[static_cast<std::size_t>(a)].s = AxisState{p(a), v(a)};
    }
  }

  /// The newest frame whose latency has elapsed by now (older arrived ones are dropped, as the loop
  /// only forwards the newest).
  std::optional<PositionMeasurement> arrived() {
    std::optional<PositionMeasurement> out;
    while (!in_flight_.empty() && in_flight_.front().timestamp_ns + cfg_.latency_ns <= t_ns_) {
      out = in_flight_.front();
      in_flight_.pop_front();
    }
    return out;
  }

  /// Stops (or restarts) the tracker: no further frames are captured.
  void set_tracking(bool on) { tracking_ = on; }

 private:
  SimSettings cfg_;
  std::mt19937 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::array<TruthAxis, kMaxAxes> truth_{};
  std::int64_t t_ns_ = 0;
  std::uint32_t seq_ = 0;
  bool tracking_ = true;
  std::deque<PositionMeasurement> in_flight_;
};

/// A known, smooth test gradient [T/m]: 2 mT/m at 0.3 Hz, phase-shifted per axis. Its acceleration
/// a5 u = 0.33 m/s^2 moves the robot ~2 mm/s relative to the blood (a5 u / |a1|), so velocity and flow
/// differ and the drag nonlinearity is exercised.
inline AxisVector test_gradient(double t_s) {
  AxisVector u;
  for (int a = 0; a < kMaxAxes; ++a) u(a) = 2e-3 * std::sin(2.0 * std::numbers::pi * 0.3 * t_s + a);
  return u;
}

/// One loop cycle as the firmware runs it: the plant moves under u over [t_{k-1}, t_k), then
/// propagate(t_k, u), then the newest arrived frame, if any. Returns the frame's result.
template <class Estimator>
std::optional<MeasurementResult> run_cycle(PlantSim& sim, Estimator& est, const AxisVector& u) {
  sim.step(u);
  est.propagate(sim.now_ns(), u);
  if (auto m = sim.arrived()) return est.add_measurement(*m);
  return std::nullopt;
}

}  // namespace ema::control::estimation::testing
