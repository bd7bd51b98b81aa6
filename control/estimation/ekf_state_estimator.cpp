#include "control/estimation/ekf_state_estimator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace ema::control::estimation {
namespace {

// The flow-change test runs once the heart rate's bound (rate_tracker.hpp) is under 0.02 Hz, the lock
// tolerance of the rate tests: from the default prior's reach of 1 Hz, ln(50) = 3.9 loop time constants.
constexpr double kChangeTestBoundRadS = 2.0 * std::numbers::pi * 0.02;

// Longest gap a single propagate() integrates in fixed steps; beyond it the steps grow (RK4 on the
// Stokes drag stays stable up to ~2.78 / 153.6 s = 18 ms per step, i.e. gaps of 18 s).
constexpr std::int64_t kMaxSubsteps = 1000;

}  // namespace

EkfStateEstimator::EkfStateEstimator(const EstimatorConfig& cfg)
    : cfg_(cfg),
      models_{make_axis_model(cfg, 0), make_axis_model(cfg, 1), make_axis_model(cfg, 2)},
      rate_limits_(make_rate_limits(cfg)),
      r_m2_(cfg.measurement_sigma_m * cfg.measurement_sigma_m),
      gate_nis_(cfg.effective_gate_nis()),
      starvation_ns_(std::llround(cfg.starvation_periods / cfg.measurement_rate_hz * kNsPerS)),
      capacity_(cfg.history_capacity) {
  assert(!cfg.validate().has_value());
}

EkfStateEstimator::Slot& EkfStateEstimator::slot(int age) {
  return ring_[static_cast<std::size_t>((head_ - age + capacity_) % capacity_)];
}

const EkfStateEstimator::Slot& EkfStateEstimator::slot(int age) const {
  return ring_[static_cast<std::size_t>((head_ - age + capacity_) % capacity_)];
}

bool EkfStateEstimator::finite_on_axes(const AxisVector& v) const {
  return v.head(cfg_.axes).allFinite();
}

void EkfStateEstimator::reset(const PositionMeasurement& first) {
  if (!finite_on_axes(first.position_m)) {
    ++rejected_other_;
    return;
  }
  head_ = 0;
  count_ = 1;
  Slot& s = ring_[0];
  s.t_ns = first.timestamp_ns;
  s.u_tpm.setZero();
  s.n_meas = 0;
  s.rate = initial_rate(rate_limits_, 2.0 * std::numbers::pi * cfg_.heart_rate_hz);
  for (int a = 0; a < kMaxAxes; ++a) {
    const auto i = static_cast<std::size_t>(a);
    if (a < cfg_.axes) {
      initial_axis(cfg_, models_[i], first.position_m(a), s.x[i], s.p[i]);
    } else {
      s.x[i].setZero();
      s.p[i].setZero();
    }
  }
  x_now_ = s.x;
  p_now_ = s.p;
  rate_now_ = s.rate;
  last_accept_ns_ = first.timestamp_ns;
  newest_meas_ns_ = first.timestamp_ns;
  last_nis_ = 0.0;
  consecutive_outliers_ = 0;
  changes_.clear();
}

void EkfStateEstimator::predict_all(States& x, Covariances& p, const RateState& rate, const AxisVector& u,
                                    std::int64_t from_ns, std::int64_t to_ns) const {
  const std::int64_t span_ns = to_ns - from_ns;
  if (span_ns <= 0) return;
  const double span_s = to_seconds(span_ns);
  const auto steps = std::clamp<std::int64_t>(
      static_cast<std::int64_t>(std::ceil(span_s / models_[0].max_step_s - 1e-9)), 1, kMaxSubsteps);
  // The step's trigonometry depends only on the heart rate and the step, the same on every axis; the rate
  // changes only at an update, so consecutive calls (the replay of a late frame, the next cycle) mostly
  // ask for the rotation of the call before, kept in trig_.
  const double dt_s = span_s / static_cast<double>(steps);
  if (!(trig_.omega_rad_s == rate.omega_rad_s && trig_.dt_s == dt_s)) trig_ = make_step_trig(rate.omega_rad_s, dt_s);
  StepTrig trig = trig_;
  trig.phase_diffusion_rad2_s = phase_diffusion_rad2_s(rate_limits_, rate);
  for (std::int64_t k = 0; k < steps; ++k) {
    // The drag depends on the relative velocity vector: each axis's filter takes the others' relative
    // velocities from the estimate at the start of the step (docs/estimator.md, "Vector drag").
    std::array<double, kMaxAxes> w2{};
    for (int a = 0; a < cfg_.axes; ++a) {
      const auto i = static_cast<std::size_t>(a);
      const double w = x[i](kVel) - axis_flow(x[i]);
      w2[i] = w * w;
    }
    std::array<double, kMaxAxes> others{};
    for (int a = 0; a < cfg_.axes; ++a) {
      for (int b = 0; b < cfg_.axes; ++b) {
        if (b != a) others[static_cast<std::size_t>(a)] += w2[static_cast<std::size_t>(b)];
      }
    }
    predict_axes(models_, cfg_.axes, trig, u, others, x, p);
  }
}

void EkfStateEstimator::update_all(States& x, Covariances& p, RateState& rate,
                                   const AxisVector& z) const {
  PhaseDetector turn;
  for (int a = 0; a < cfg_.axes; ++a) {
    const auto i = static_cast<std::size_t>(a);
    const int harmonics = models_[i].harmonics;
    std::array<double, 3 * kMaxHarmonics> prior{};  // c, s and variance of each harmonic
    for (int k = 1; k <= harmonics; ++k) {
      const int h = harmonic_index(k);
      const auto j = static_cast<std::size_t>(3 * (k - 1));
      prior[j] = x[i](h);
      prior[j + 1] = x[i](h + 1);
      prior[j + 2] = p[i](h, h) + p[i](h + 1, h + 1);
    }
    update_axis(models_[i], z(a), r_m2_, x[i], p[i]);
    for (int k = 1; k <= harmonics; ++k) {
      const int h = harmonic_index(k);
      const auto j = static_cast<std::size_t>(3 * (k - 1));
      turn.add(k, prior[j], prior[j + 1], prior[j + 2], x[i](h), x[i](h + 1));
    }
  }
  rate = track_rate(rate_limits_, rate, turn);
  if (locked_below_octave(rate_limits_, rate, turn, cfg_.harmonics)) {
    rate = initial_rate(rate_limits_, 2.0 * rate.omega_rad_s);
    const double pulse_var = cfg_.pulse_prior_sigma_mps * cfg_.pulse_prior_sigma_mps;
    for (int a = 0; a < cfg_.axes; ++a) {
      const auto i = static_cast<std::size_t>(a);
      if (models_[i].harmonics >= 2) promote_second_harmonic(pulse_var, x[i], p[i]);
    }
  }
}

void EkfStateEstimator::run_slot(const Slot& s, std::int64_t until_ns, States& x, Covariances& p,
                                 RateState& rate) const {
  x = s.x;
  p = s.p;
  rate = s.rate;
  std::int64_t t = s.t_ns;
  for (int k = 0; k < s.n_meas; ++k) {
    const StoredMeasurement& m = s.meas[static_cast<std::size_t>(k)];
    if (m.timestamp_ns > until_ns) break;
    predict_all(x, p, rate, s.u_tpm, t, m.timestamp_ns);
    update_all(x, p, rate, m.position_m);
    t = m.timestamp_ns;
  }
  predict_all(x, p, rate, s.u_tpm, t, until_ns);
}

void EkfStateEstimator::replay_from(int age) {
  for (int a = age; a > 0; --a) {
    Slot& next = slot(a - 1);
    run_slot(slot(a), next.t_ns, next.x, next.p, next.rate);
  }
  const Slot& head = slot(0);
  run_slot(head, head.t_ns, x_now_, p_now_, rate_now_);
}

void EkfStateEstimator::propagate(std::int64_t now_ns, const AxisVector& applied_u_tpm) {
  if (count_ == 0) return;
  Slot& head = slot(0);
  if (now_ns <= head.t_ns) return;
  AxisVector u = AxisVector::Zero();
  for (int a = 0; a < cfg_.axes; ++a) {
    u(a) = std::isfinite(applied_u_tpm(a)) ? applied_u_tpm(a) : 0.0;
  }
  head.u_tpm = u;
  const int next_index = (head_ + 1) % capacity_;
  Slot& next = ring_[static_cast<std::size_t>(next_index)];
  run_slot(head, now_ns, next.x, next.p, next.rate);
  next.t_ns = now_ns;
  next.u_tpm.setZero();
  next.n_meas = 0;
  head_ = next_index;
  count_ = std::min(count_ + 1, capacity_);
  x_now_ = next.x;
  p_now_ = next.p;
  rate_now_ = next.rate;
}

void EkfStateEstimator::reopen_flow_level(Slot& s) const {
  const double prior_mean_var = cfg_.flow_prior_sigma_mps * cfg_.flow_prior_sigma_mps;
  // The smallest step worth re-opening for on its own: the speed that moves the robot by one noise sigma
  // in one frame period, below which the frames cannot tell a step from noise.
  const double resolvable = cfg_.measurement_sigma_m * cfg_.measurement_rate_hz;
  for (int a = 0; a < cfg_.axes; ++a) {
    const auto i = static_cast<std::size_t>(a);
    AxisStateVector& x = s.x[i];
    AxisCovariance& p = s.p[i];
    const AxisStateVector& active = models_[i].active;
    if (active(kMean) == 0.0) continue;  // no flow on this axis
    // A vessel's flow steps as a whole (eq. 30 halves mean and pulse alike): the flow states f = (m, c1,
    // s1, ...) may have been scaled, f -> (1 + l) f, by a factor l of 1-sigma 1 (anything from a stop to
    // a doubling), which is the one direction f f' / 1 of the flow block, with the phase kept. One frame
    // measures that one scale. Opening mean and harmonics apart (each by its prior) leaves them to be
    // told apart by a few noisy frames instead: at 30 Hz the next frames then split the step wrongly
    // between them (a mean of -2 mm/s against the true 1.5), the frames after gate out and the filter
    // declares divergence. The flow's size is capped by the prior at reset, and the level gets the
    // resolvable step on its own (a flow that steps from, or to, rest).
    AxisStateVector f = AxisStateVector::Zero();
    f(kMean) = x(kMean);
    for (int k = 1; k <= models_[i].harmonics; ++k) f.segment<2>(harmonic_index(k)) = x.segment<2>(harmonic_index(k));
    const double size2 = f.squaredNorm();
    if (size2 > prior_mean_var) f *= std::sqrt(prior_mean_var / size2);
    p += f * f.transpose();
    p(kMean, kMean) += resolvable * resolvable;
  }
}

MeasurementResult EkfStateEstimator::reject(MeasurementResult why) {
  if (why == MeasurementResult::kRejectedTooOld) {
    ++rejected_too_old_;
  } else {
    ++rejected_other_;
  }
  return why;
}

int EkfStateEstimator::age_of(std::int64_t t_ns) const {
  int age = 0;
  while (slot(age).t_ns > t_ns) ++age;  // ends at count_ - 1 at the latest
  return age;
}

bool EkfStateEstimator::slot_refuses(const Slot& s, const PositionMeasurement& m) {
  for (int k = 0; k < s.n_meas; ++k) {
    const StoredMeasurement& old = s.meas[static_cast<std::size_t>(k)];
    if (old.timestamp_ns == m.timestamp_ns && old.sequence == m.sequence) return true;
  }
  return s.n_meas == kMeasPerSlot;
}

double EkfStateEstimator::prior_nis(const Slot& s, const PositionMeasurement& m, AxisVector& z) const {
  States x;
  Covariances p;
  RateState rate;
  run_slot(s, m.timestamp_ns, x, p, rate);
  double nis = 0.0;
  for (int a = 0; a < cfg_.axes; ++a) {
    const auto i = static_cast<std::size_t>(a);
    const Innovation inn = innovation(x[i], p[i], m.position_m(a), r_m2_);
    nis += inn.residual_m * inn.residual_m / inn.variance_m2;
    z(a) = inn.residual_m / std::sqrt(inn.variance_m2);
  }
  return nis;
}

bool EkfStateEstimator::flow_changed(const AxisVector& z, std::int64_t t_ns) {
  // While the heart rate is being acquired the innovations carry the acquisition's transient, not white
  // noise: the test starts once the rate's bound is under kChangeTestBound.
  if (rate_now_.bound_rad_s > kChangeTestBoundRadS) return false;
  bool alarm = false;
  for (int a = 0; a < cfg_.axes; ++a) {
    if (models_[static_cast<std::size_t>(a)].active(kMean) == 0.0) continue;  // no flow on this axis
    alarm = changes_.add(a, z(a), t_ns) || alarm;
  }
  if (!alarm) return false;
  // Re-open where the change began (the oldest stored cycle if it began before), then replay: the frames
  // since the change are re-applied to a flow free to move.
  const int age = age_of(std::max(changes_.change_ns(), slot(count_ - 1).t_ns));
  reopen_flow_level(slot(age));
  replay_from(age);
  changes_.clear();
  ++flow_changes_;
  return true;
}

std::optional<double> EkfStateEstimator::gate(Slot& s, int age, const PositionMeasurement& m) {
  AxisVector z = AxisVector::Zero();
  double nis = prior_nis(s, m, z);
  // A step in the flow, detected before the gate would reject the truth: gate against the re-opened prior.
  if (flow_changed(z, m.timestamp_ns)) nis = prior_nis(s, m, z);
  if (nis <= gate_nis_) return nis;
  ++consecutive_outliers_;
  // A run of gated frames on a healthy tracker is what a step in the flow looks like (eq. 30 halves it):
  // the flow states are far more certain than they should be. Re-open their covariance where the run
  // began, at the newest accepted frame (the oldest stored cycle if that is older), replay to the present
  // and gate the frame once more; a real outlier still fails and counts on toward divergence. Re-opened at
  // the frame's own time instead, the flow would have to explain the drift of the whole run within
  // that one cycle: at 30 Hz, 100 um in 1 ms, a flow off by a hundred times the step.
  if (consecutive_outliers_ != kReopenAfterOutliers) return std::nullopt;
  const int from = std::max(age, age_of(std::max(newest_meas_ns_, slot(count_ - 1).t_ns)));
  reopen_flow_level(slot(from));
  replay_from(from);
  const double reopened_nis = prior_nis(s, m, z);
  ++flow_reopened_;
  if (!(reopened_nis <= gate_nis_)) return std::nullopt;
  return reopened_nis;
}

void EkfStateEstimator::insert_in_time_order(Slot& s, const PositionMeasurement& m) {
  int pos = s.n_meas;
  while (pos > 0 && s.meas[static_cast<std::size_t>(pos - 1)].timestamp_ns > m.timestamp_ns) {
    s.meas[static_cast<std::size_t>(pos)] = s.meas[static_cast<std::size_t>(pos - 1)];
    --pos;
  }
  s.meas[static_cast<std::size_t>(pos)] = StoredMeasurement{m.timestamp_ns, m.position_m, m.sequence};
  ++s.n_meas;
}

MeasurementResult EkfStateEstimator::add_measurement(const PositionMeasurement& m) {
  if (!(m.quality > 0.0) || !finite_on_axes(m.position_m)) {
    return reject(MeasurementResult::kRejectedNonFinite);
  }
  if (count_ == 0) {
    reset(m);
    ++accepted_;
    return MeasurementResult::kAccepted;
  }
  if (m.timestamp_ns > slot(0).t_ns) return reject(MeasurementResult::kRejectedFromFuture);
  if (m.timestamp_ns < slot(count_ - 1).t_ns) return reject(MeasurementResult::kRejectedTooOld);

  const int age = age_of(m.timestamp_ns);
  Slot& s = slot(age);
  if (slot_refuses(s, m)) return reject(MeasurementResult::kRejectedOutlier);
  // Gate on the prior at the measurement's own time.
  const std::optional<double> nis = gate(s, age, m);
  if (!nis) return reject(MeasurementResult::kRejectedOutlier);

  // Insert in time order (after equal timestamps), then replay to the present.
  insert_in_time_order(s, m);
  replay_from(age);

  last_nis_ = *nis;
  consecutive_outliers_ = 0;
  ++accepted_;
  last_accept_ns_ = slot(0).t_ns;
  newest_meas_ns_ = std::max(newest_meas_ns_, m.timestamp_ns);
  return MeasurementResult::kAccepted;
}

StateEstimate EkfStateEstimator::estimate() const {
  StateEstimate e;
  if (count_ == 0) return e;
  bool finite = true;
  for (int a = 0; a < cfg_.axes; ++a) {
    const AxisStateVector& x = x_now_[static_cast<std::size_t>(a)];
    e.position_m(a) = x(kPos);
    e.velocity_mps(a) = x(kVel);
    e.flow_mps(a) = axis_flow(x);
    finite = finite && x.allFinite();
  }
  e.valid = finite;
  return e;
}

EstimatorHealth EkfStateEstimator::health() const {
  EstimatorHealth h;
  h.accepted = accepted_;
  h.rejected_too_old = rejected_too_old_;
  h.rejected_other = rejected_other_;
  if (count_ == 0) {
    h.starved = true;
    return h;
  }
  const std::int64_t now_ns = slot(0).t_ns;
  h.time_since_measurement_s = to_seconds(now_ns - newest_meas_ns_);
  h.starved = now_ns - last_accept_ns_ > starvation_ns_;
  h.nis = last_nis_;
  bool finite = true;
  for (int a = 0; a < cfg_.axes; ++a) {
    const auto i = static_cast<std::size_t>(a);
    const AxisCovariance& p = p_now_[i];
    finite = finite && p.allFinite() && x_now_[i].allFinite();
    h.position_sigma_m(a) = std::sqrt(std::max(0.0, p(kPos, kPos)));
    h.velocity_sigma_mps(a) = std::sqrt(std::max(0.0, p(kVel, kVel)));
    h.flow_sigma_mps(a) = std::sqrt(std::max(0.0, axis_flow_variance(p)));
  }
  h.diverged = !finite || (h.position_sigma_m.head(cfg_.axes).array() > cfg_.max_position_sigma_m).any() ||
               consecutive_outliers_ >= cfg_.max_consecutive_outliers;
  return h;
}

double EkfStateEstimator::heart_rate_hz() const { return rate_now_.omega_rad_s / (2.0 * std::numbers::pi); }

void EkfStateEstimator::set_heart_rate_hz(double hz) {
  if (count_ == 0 || !std::isfinite(hz)) return;
  const double w = std::clamp(2.0 * std::numbers::pi * hz, rate_limits_.min_rad_s, rate_limits_.max_rad_s);
  // A known rate: no uncertainty left to diffuse the phase.
  rate_now_ = RateState{w, 0.0, 0.0};
  slot(0).rate = rate_now_;
}

}  // namespace ema::control::estimation
