#include "control/estimation/axis_ekf.hpp"

#include "control/estimation/vector_drag.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace ema::control::estimation {

namespace {

// The states a model uses are a prefix of [p, v, m, c1, s1, c2, s2] (make_axis_model), the rest pinned
// to 0 with zero covariance: the covariance is propagated and updated on that N x N block alone, with
// fixed-size types (N = 2, 3, 5 or 7).

/// F = exp(A dt) to third order, I + a + a^2/2 + a^3/6 with a = A dt, written out from a's structure
/// instead of formed by dense products. With s = slope dt, h = dt and w = k omega dt for harmonic k, a has
/// a(p, v) = h, a(v, v) = s, a(v, j) = -s for j = m and every c_k, and the rotation blocks
/// [[0, w], [-w, 0]] on (c_k, s_k); a is block upper triangular (the (p, v) block above the flow block),
/// so the powers of a give, with e = s (1 + s/2 + s^2/6) and g = s (1/2 + s/6):
///   F(p, p) = 1, F(p, v) = h (1 + s/2 + s^2/6), F(v, v) = 1 + e,
///   F(p, m) = -h g,  F(v, m) = -e,  F(m, m) = 1,
///   F(p, c_k) = -h g, F(v, c_k) = -e + s w^2 / 6, F(p, s_k) = -h s w / 6, F(v, s_k) = -g w,
///   F(c_k, c_k) = F(s_k, s_k) = 1 - w^2/2, F(c_k, s_k) = -F(s_k, c_k) = w - w^3/6,
/// every other entry 0 (the flow rows never see p or v). These are the Horner form's entries, the same
/// to within rounding.
template <int N>
struct Transition {
  static constexpr int kHarmonics = N > kMean ? (N - 3) / 2 : 0;  // = model.harmonics (make_axis_model)
  double pv = 0.0, vv = 0.0;
  std::array<double, N> p{}, v{};  ///< F(p, j) and F(v, j) for the flow columns j >= kMean (else 0)
  std::array<double, kHarmonics + 1> rc{}, rs{};  ///< F(c_k, c_k) and F(c_k, s_k) of harmonic k at [k - 1]

  Transition(double slope, double omega_rad_s, double dt) {
    const double s = slope * dt;
    const double g = s * (0.5 + s * (1.0 / 6.0));
    const double e = s * (1.0 + s * (0.5 + s * (1.0 / 6.0)));
    pv = dt * (1.0 + s * (0.5 + s * (1.0 / 6.0)));
    vv = 1.0 + e;
    if constexpr (N > kMean) {
      p[kMean] = -dt * g;
      v[kMean] = -e;
    }
    for (int k = 1; k <= kHarmonics; ++k) {
      const auto i = static_cast<std::size_t>(harmonic_index(k));
      const auto j = static_cast<std::size_t>(k - 1);
      const double w = k * omega_rad_s * dt;
      p[i] = -dt * g;
      v[i] = -e + s * w * w * (1.0 / 6.0);
      p[i + 1] = -dt * s * w * (1.0 / 6.0);
      v[i + 1] = -g * w;
      rc[j] = 1.0 - 0.5 * w * w;
      rs[j] = w - w * w * w * (1.0 / 6.0);
    }
  }

  /// X F': every column of the result a combination of X's columns, at most N - 1 of them (a dense
  /// product would take N).
  template <class M>
  M times_transpose(const M& x) const {
    M y;
    y.col(kPos) = x.col(kPos) + pv * x.col(kVel);
    y.col(kVel) = vv * x.col(kVel);
    for (int j = kMean; j < N; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      y.col(kPos) += p[ju] * x.col(j);
      y.col(kVel) += v[ju] * x.col(j);
    }
    if constexpr (N > kMean) y.col(kMean) = x.col(kMean);
    for (int k = 1; k <= kHarmonics; ++k) {
      const int i = harmonic_index(k);
      const auto j = static_cast<std::size_t>(k - 1);
      y.col(i) = rc[j] * x.col(i) + rs[j] * x.col(i + 1);
      y.col(i + 1) = rc[j] * x.col(i + 1) - rs[j] * x.col(i);
    }
    return y;
  }
};

/// P <- F (P + Qc dt/2) F' + Qc dt/2 on the used block: the trapezoidal discretisation of the process
/// noise, (F Qc F' + Qc) dt / 2, with F = exp(A dt) to third order (|slope dt| ~ 0.15 at 1 kHz, so the
/// omitted fourth-order term is ~2e-5 of the step), plus the phase diffusion of the rate's uncertainty.
template <int N>
void propagate_covariance(const AxisModel& model, const StepTrig& trig, double slope, const AxisStateVector& x,
                          AxisCovariance& p_full) {
  using M = Eigen::Matrix<double, N, N>;
  using V = Eigen::Matrix<double, N, 1>;
  const double dt = trig.dt_s;
  constexpr int kHarmonics = Transition<N>::kHarmonics;
  const Transition<N> f(slope, trig.omega_rad_s, dt);

  V half_q = V::Constant(model.q_pulse);
  half_q(kPos) = 0.0;
  half_q(kVel) = model.q_accel;
  if constexpr (N > kMean) half_q(kMean) = model.q_mean;
  half_q *= 0.5 * dt;
  M pb = p_full.template topLeftCorner<N, N>();
  pb.diagonal() += half_q;
  // F pb F' with pb symmetric: (pb F')' F' = F pb F', two passes of column combinations.
  const M pbft = f.times_transpose(pb);
  M pn = f.times_transpose(M(pbft.transpose()));
  pn.diagonal() += half_q;
  // The rate's uncertainty diffuses harmonic k's phase by k^2 D: noise along its direction of rotation
  // d(c, s)/dw = (s, -c) t, of density k^2 D (c^2 + s^2) (rate_tracker.hpp).
  for (int k = 1; k <= kHarmonics; ++k) {
    const int i = harmonic_index(k);
    const double d = k * k * trig.phase_diffusion_rad2_s * dt;
    const double c = x(i), s = x(i + 1);
    pn(i, i) += d * s * s;
    pn(i + 1, i + 1) += d * c * c;
    pn(i, i + 1) -= d * c * s;
    pn(i + 1, i) -= d * c * s;
  }
  p_full.template topLeftCorner<N, N>() = 0.5 * (pn + pn.transpose());
}

/// Kalman update of the used block with a position measurement, H = e_pos'. The Joseph form
/// (I - K H) P (I - K H)' + K r K' written out for the scalar measurement: with c = P H' (P's position
/// column) and S = c_pos + r, it is P - K c' - c K' + S K K' for any gain K, an identity, not the
/// optimal-gain shortcut P - c c' / S. So it is the Joseph form itself: a congruence of P plus r K K',
/// positive semi-definite whenever P is (in exact arithmetic, as the product form was; in floating point
/// each entry is a sum of four rounded terms, as in the product form, the same to within rounding), and
/// first-order insensitive to an error in K; at O(N^2) instead of two dense N x N products. Each entry
/// (i, j) with j >= i is computed once from the upper triangle (P is exactly symmetric: every prediction
/// ends by symmetrising) and mirrored, so the result is exactly symmetric too.
template <int N>
void update_states(double z_m, double r_m2, AxisStateVector& x_full, AxisCovariance& p_full) {
  using V = Eigen::Matrix<double, N, 1>;
  auto p = p_full.template topLeftCorner<N, N>();
  const double residual = z_m - x_full(kPos);
  const double variance = p(kPos, kPos) + r_m2;
  const V c = p.col(kPos);
  const V k = c / variance;
  x_full.template head<N>() += k * residual;
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i <= j; ++i) {
      const double pij = p(i, j) - k(i) * c(j) - c(i) * k(j) + variance * k(i) * k(j);
      p(i, j) = pij;
      p(j, i) = pij;
    }
  }
}

}  // namespace

AxisModel make_axis_model(const EstimatorConfig& cfg, int axis) {
  AxisModel m;
  m.plant = cfg.plant;
  m.q_accel = cfg.accel_noise_psd;
  m.q_mean = cfg.flow_mean_noise_psd;
  m.q_pulse = cfg.flow_pulse_noise_psd;
  m.max_step_s = 1.0 / cfg.loop_rate_hz;
  m.active = AxisStateVector::Ones();
  const FlowModel model = (cfg.flow_axis < 0 || cfg.flow_axis == axis) ? cfg.flow_model : FlowModel::kZero;
  m.harmonics = model == FlowModel::kPeriodic ? cfg.harmonics : 0;
  for (int k = m.harmonics + 1; k <= kMaxHarmonics; ++k) {
    m.active(harmonic_index(k)) = 0.0;
    m.active(harmonic_index(k) + 1) = 0.0;
  }
  if (model == FlowModel::kZero) m.active(kMean) = 0.0;
  m.states = model == FlowModel::kZero ? 2 : 3 + 2 * m.harmonics;
  return m;
}

void initial_axis(const EstimatorConfig& cfg, const AxisModel& model, double position_m,
                  AxisStateVector& x, AxisCovariance& p) {
  x.setZero();
  x(kPos) = position_m;
  x(kMean) = cfg.flow_prior_mps;
  AxisStateVector var = AxisStateVector::Constant(cfg.pulse_prior_sigma_mps * cfg.pulse_prior_sigma_mps);
  var(kPos) = cfg.measurement_sigma_m * cfg.measurement_sigma_m;
  var(kVel) = cfg.velocity_prior_sigma_mps * cfg.velocity_prior_sigma_mps;
  var(kMean) = cfg.flow_prior_sigma_mps * cfg.flow_prior_sigma_mps;
  x = x.cwiseProduct(model.active);
  p = var.cwiseProduct(model.active).asDiagonal();
}

StepTrig make_step_trig(double omega_rad_s, double dt_s) {
  StepTrig t;
  t.dt_s = dt_s;
  t.omega_rad_s = omega_rad_s;
  const double half = 0.5 * omega_rad_s * dt_s;
  t.cos_half[0] = std::cos(half);
  t.sin_half[0] = std::sin(half);
  t.cos_full[0] = std::cos(2.0 * half);
  t.sin_full[0] = std::sin(2.0 * half);
  // Harmonic k + 1 from harmonic k and the fundamental: the angle-addition formulas.
  for (std::size_t k = 1; k < kMaxHarmonics; ++k) {
    t.cos_half[k] = t.cos_half[k - 1] * t.cos_half[0] - t.sin_half[k - 1] * t.sin_half[0];
    t.sin_half[k] = t.sin_half[k - 1] * t.cos_half[0] + t.cos_half[k - 1] * t.sin_half[0];
    t.cos_full[k] = t.cos_full[k - 1] * t.cos_full[0] - t.sin_full[k - 1] * t.sin_full[0];
    t.sin_full[k] = t.sin_full[k - 1] * t.cos_full[0] + t.cos_full[k - 1] * t.sin_full[0];
  }
  return t;
}

void predict_axes(const std::array<AxisModel, kMaxAxes>& models, int axes, const StepTrig& trig,
                  const AxisVector& u_tpm, const std::array<double, kMaxAxes>& others_m2s2,
                  std::array<AxisStateVector, kMaxAxes>& x, std::array<AxisCovariance, kMaxAxes>& p) {
  using Lanes = Eigen::Array<double, kMaxAxes, 1>;
  const double dt = trig.dt_s;
  std::array<AxisStateVector, kMaxAxes> next;
  Lanes position = Lanes::Zero(), velocity = Lanes::Zero();
  Lanes flow_start = Lanes::Zero(), flow_mid = Lanes::Zero(), flow_end = Lanes::Zero();
  for (int a = 0; a < axes; ++a) {
    const auto ia = static_cast<std::size_t>(a);
    const AxisStateVector& xa = x[ia];
    // The harmonics rotate exactly; the flow seen by RK4 at the start, middle and end of the step.
    const double m = xa(kMean);
    flow_start(a) = m;
    flow_mid(a) = m;
    flow_end(a) = m;
    next[ia] = xa;
    for (int k = 1; k <= models[ia].harmonics; ++k) {
      const int i = harmonic_index(k);
      const auto j = static_cast<std::size_t>(k - 1);
      const double c = xa(i), s = xa(i + 1);
      flow_start(a) += c;
      flow_mid(a) += trig.cos_half[j] * c + trig.sin_half[j] * s;
      next[ia](i) = trig.cos_full[j] * c + trig.sin_full[j] * s;
      next[ia](i + 1) = -trig.sin_full[j] * c + trig.cos_full[j] * s;
      flow_end(a) += next[ia](i);
    }
    position(a) = xa(kPos);
    velocity(a) = xa(kVel);
  }
  // Every axis's RK4 step at once, lane a the operations of plant.hpp's rk4_axis_step on axis a alone (the
  // vector drag at the others' held speed, or the one-axis drag where they are at rest in the blood).
  const auto accel = [&](const Lanes& v, const Lanes& flow) {
    Lanes out = Lanes::Zero();
    for (int a = 0; a < axes; ++a) {
      const auto ia = static_cast<std::size_t>(a);
      out(a) = vector_drag_accel(models[ia].plant, v(a) - flow(a), others_m2s2[ia]) + models[ia].plant.a5 * u_tpm(a);
    }
    return out;
  };
  Lanes position_out, velocity_out;
  rk4_scheme(position, velocity, flow_start, flow_mid, flow_end, dt, accel, position_out, velocity_out);

  for (int a = 0; a < axes; ++a) {
    const auto ia = static_cast<std::size_t>(a);
    const AxisModel& model = models[ia];
    // Jacobian at the start of the step.
    const double slope = vector_drag_slope(model.plant, x[ia](kVel) - flow_start(a), others_m2s2[ia]);
    switch (model.states) {
      case 2: propagate_covariance<2>(model, trig, slope, x[ia], p[ia]); break;
      case 3: propagate_covariance<3>(model, trig, slope, x[ia], p[ia]); break;
      case 5: propagate_covariance<5>(model, trig, slope, x[ia], p[ia]); break;
      default: propagate_covariance<kAxisStates>(model, trig, slope, x[ia], p[ia]); break;
    }
    next[ia](kPos) = position_out(a);
    next[ia](kVel) = velocity_out(a);
    x[ia] = next[ia].cwiseProduct(model.active);
  }
}

void update_axis(const AxisModel& model, double z_m, double r_m2, AxisStateVector& x,
                 AxisCovariance& p) {
  switch (model.states) {
    case 2: update_states<2>(z_m, r_m2, x, p); break;
    case 3: update_states<3>(z_m, r_m2, x, p); break;
    case 5: update_states<5>(z_m, r_m2, x, p); break;
    default: update_states<kAxisStates>(z_m, r_m2, x, p); break;
  }
}

void promote_second_harmonic(double pulse_var_m2s2, AxisStateVector& x, AxisCovariance& p) {
  const int first = harmonic_index(1), second = harmonic_index(2);
  x.segment<2>(first) = x.segment<2>(second);
  x.segment<2>(second).setZero();
  // Rows and columns of the second harmonic move to the first; the new second is uncorrelated.
  p.block<2, kAxisStates>(first, 0) = p.block<2, kAxisStates>(second, 0);
  p.block<kAxisStates, 2>(0, first) = p.block<kAxisStates, 2>(0, second);
  p.block<2, kAxisStates>(second, 0).setZero();
  p.block<kAxisStates, 2>(0, second).setZero();
  p(second, second) = pulse_var_m2s2;
  p(second + 1, second + 1) = pulse_var_m2s2;
}

double axis_flow_variance(const AxisCovariance& p) {
  // flow = h' x with h = e_m + sum_k e_ck: var = h' P h.
  AxisStateVector h = AxisStateVector::Zero();
  h(kMean) = 1.0;
  for (int k = 1; k <= kMaxHarmonics; ++k) h(harmonic_index(k)) = 1.0;
  return h.dot(p * h);
}

}  // namespace ema::control::estimation
