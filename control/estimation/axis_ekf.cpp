#include "control/estimation/axis_ekf.hpp"

#include <cmath>
#include <numbers>

namespace ema::control::estimation {

AxisModel make_axis_model(const EstimatorConfig& cfg, int axis) {
  AxisModel m;
  m.plant = cfg.plant;
  m.omega_rad_s = 2.0 * std::numbers::pi * cfg.heart_rate_hz;
  m.q_accel = cfg.accel_noise_psd;
  m.q_mean = cfg.flow_mean_noise_psd;
  m.q_pulse = cfg.flow_pulse_noise_psd;
  m.max_step_s = 1.0 / cfg.loop_rate_hz;
  m.active = AxisStateVector::Ones();
  const FlowModel model = (cfg.flow_axis < 0 || cfg.flow_axis == axis) ? cfg.flow_model : FlowModel::kZero;
  if (model != FlowModel::kPeriodic) {
    m.active(kH1) = 0.0;
    m.active(kH2) = 0.0;
  }
  if (model == FlowModel::kZero) m.active(kMean) = 0.0;
  return m;
}

void initial_axis(const EstimatorConfig& cfg, const AxisModel& model, double position_m,
                  AxisStateVector& x, AxisCovariance& p) {
  x << position_m, 0.0, cfg.flow_prior_mps, 0.0, 0.0;
  AxisStateVector var;
  var << cfg.measurement_sigma_m * cfg.measurement_sigma_m,
      cfg.velocity_prior_sigma_mps * cfg.velocity_prior_sigma_mps,
      cfg.flow_prior_sigma_mps * cfg.flow_prior_sigma_mps,
      cfg.pulse_prior_sigma_mps * cfg.pulse_prior_sigma_mps,
      cfg.pulse_prior_sigma_mps * cfg.pulse_prior_sigma_mps;
  x = x.cwiseProduct(model.active);
  p = var.cwiseProduct(model.active).asDiagonal();
}

StepTrig make_step_trig(const AxisModel& model, double dt_s) {
  StepTrig t;
  t.dt_s = dt_s;
  const double half = 0.5 * model.omega_rad_s * dt_s;
  t.cos_half = std::cos(half);
  t.sin_half = std::sin(half);
  t.cos_full = std::cos(2.0 * half);
  t.sin_full = std::sin(2.0 * half);
  return t;
}

void predict_axis(const AxisModel& model, const StepTrig& trig, double u_tpm, AxisStateVector& x,
                  AxisCovariance& p) {
  const double dt = trig.dt_s;
  const double w = model.omega_rad_s;
  const double m = x(kMean);
  const double h1 = x(kH1);
  const double h2 = x(kH2);
  // The harmonic rotates exactly; the flow seen by RK4 at the start, middle and end of the step.
  const double h1_mid = trig.cos_half * h1 + trig.sin_half * h2;
  const double h1_end = trig.cos_full * h1 + trig.sin_full * h2;
  const double h2_end = -trig.sin_full * h1 + trig.cos_full * h2;
  const double flow_start = m + h1;
  const AxisState next = rk4_step(model.plant, AxisState{x(kPos), x(kVel)}, u_tpm, flow_start,
                                  m + h1_mid, m + h1_end, dt);

  // Jacobian at the start of the step; F = exp(A dt) to third order (|slope dt| ~ 0.15 at 1 kHz, so
  // the omitted fourth-order term is ~2e-5 of the step).
  const double slope = drag_accel_slope(model.plant, x(kVel) - flow_start);
  AxisCovariance a = AxisCovariance::Zero();
  a(kPos, kVel) = 1.0;
  a(kVel, kVel) = slope;
  a(kVel, kMean) = -slope;
  a(kVel, kH1) = -slope;
  a(kH1, kH2) = w;
  a(kH2, kH1) = -w;
  a = (a * dt).eval();
  const AxisCovariance a2 = a * a;
  const AxisCovariance f = AxisCovariance::Identity() + a + 0.5 * a2 + (1.0 / 6.0) * a2 * a;

  AxisStateVector qc;
  qc << 0.0, model.q_accel, model.q_mean, model.q_pulse, model.q_pulse;
  qc = qc.cwiseProduct(model.active);
  // Trapezoidal discretisation of the process noise: Qd = (F Qc F' + Qc) dt / 2.
  AxisCovariance qd = f * qc.asDiagonal() * f.transpose();
  qd.diagonal() += qc;
  qd *= 0.5 * dt;

  const AxisCovariance mask = model.active * model.active.transpose();
  p = (f * p * f.transpose() + qd).cwiseProduct(mask);
  p = (0.5 * (p + p.transpose())).eval();

  x << next.position_m, next.velocity_mps, m, h1_end, h2_end;
  x = x.cwiseProduct(model.active);
}

void update_axis(const AxisModel& model, double z_m, double r_m2, AxisStateVector& x,
                 AxisCovariance& p) {
  const Innovation inn = innovation(x, p, z_m, r_m2);
  const AxisStateVector k = p.col(kPos) / inn.variance_m2;
  x += k * inn.residual_m;
  // Joseph form: (I - K H) P (I - K H)' + K r K', with H = e_pos'.
  AxisCovariance ikh = AxisCovariance::Identity();
  ikh.col(kPos) -= k;
  p = ikh * p * ikh.transpose() + (k * r_m2) * k.transpose();
  p = (0.5 * (p + p.transpose())).eval();
  x = x.cwiseProduct(model.active);
}

}  // namespace ema::control::estimation
