#include "tools/compare/matrix.hpp"

#include "control/chi_square.hpp"
#include "control/estimation/health_limits.hpp"
#include "firmware/sim/sim_session.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <thread>

namespace ema::compare {

const char* variant_name(Variant v) {
  switch (v) {
    case Variant::kTruth: return "truth";
    case Variant::kEkfFlow: return "ekf";
    case Variant::kEkfZeroFlow: return "ekf-zero";
    case Variant::kPid: return "pid";
  }
  return "?";
}

const char* variant_description(Variant v) {
  switch (v) {
    case Variant::kTruth: return "(a) GLC, truth estimator, flow known";
    case Variant::kEkfFlow: return "(b) GLC, EKF with flow estimation (periodic flow model)";
    case Variant::kEkfZeroFlow: return "(c) GLC, EKF with the flow assumed zero";
    case Variant::kPid: return "(d) PID baseline without linearization, EKF (flow estimation) for its velocity";
  }
  return "?";
}

const char* flow_name(control::FlowKind f) {
  switch (f) {
    case control::FlowKind::kPulsatile: return "eq29";
    case control::FlowKind::kPulsatileHalved: return "eq30";
    case control::FlowKind::kConstant: return "constant";
  }
  return "?";
}

std::vector<Cell> matrix_cells() {
  std::vector<Cell> cells;
  for (int axes : {1, 2})
    for (control::FlowKind flow :
         {control::FlowKind::kPulsatile, control::FlowKind::kPulsatileHalved, control::FlowKind::kConstant})
      for (double rate : {30.0, 100.0})
        for (double latency : {0.0, 0.010, 0.030})
          for (double sigma : {10e-6, 50e-6}) {
            Cell c;
            c.axes = axes;
            c.tracker_rate_hz = rate;
            c.latency_s = latency;
            c.noise_sigma_m = sigma;
            c.flow = flow;
            cells.push_back(c);
          }
  return cells;
}

Cell headline_cell(int axes) {
  Cell c;
  c.axes = axes;
  return c;  // the defaults are the headline: 100 Hz, 10 ms, 10 um, eq. 29 at 3 mm/s
}

namespace {

// The simulated tracker and blood flow of the cell. The noise seed is the same for every variant, so
// the variants of a cell see the same measurements as long as their trajectories agree.
void set_tracker_and_flow(firmware::Scenario& c, const Cell& cell) {
  c.sim.sensor.rate_hz = cell.tracker_rate_hz;
  c.sim.sensor.latency_s = cell.latency_s;
  c.sim.sensor.noise_sigma_m = cell.noise_sigma_m;
  c.sim.flow.kind = cell.flow;
  c.sim.flow.mean_mps = cell.flow_mean_mps;
}

// The EKF and the supervisor told what the tracker delivers, as a bench configures it; every health limit
// then follows from the tracker by the rule the controller's configuration uses
// (control/estimation/health_limits.hpp), and the supervisor's stale-position limit by its default
// (firmware/config/supervisor_config.cpp).
void tune_to_tracker(firmware::Scenario& c, const Cell& cell) {
  auto& k = c.kalman;
  k.measurement_rate_hz = cell.tracker_rate_hz;
  k.measurement_sigma_m = cell.noise_sigma_m;
  k.max_latency_s = cell.latency_s;
  // Everything else as shipped, the innovation gate included (the 99.9 % chi-square point): eq. 30's
  // step is the filter's to follow (control/estimation/ekf_state_estimator.cpp, the flow's re-open).
  c.supervisor.position_timeout_s = std::max(3.0 / cell.tracker_rate_hz, 0.05);
}

// The health limits of the variant's filter (its flow model sets how far its prior spreads).
void apply_health_limits(firmware::Scenario& c) {
  auto& k = c.kalman;
  const control::estimation::HealthLimits limits = control::estimation::derive_health_limits(k);
  k.history_capacity = limits.history_capacity;
  k.starvation_periods = limits.starvation_s * k.measurement_rate_hz;
  k.max_position_sigma_m = limits.max_position_sigma_m;
  c.observer.starvation_s = limits.starvation_s;
}

// The zero-flow variant's filter, tuned for the flow it does not model.
void tune_for_unmodelled_flow(firmware::Scenario& c, const Cell& cell) {
  auto& k = c.kalman;
  // A filter that assumes no flow must still be tuned for it, or it is no estimator at all: with the
  // flow pinned to 0 its model says w = v, so the true flow appears as a velocity offset v_f that the
  // Stokes drag pulls back within T = -1/a1 = 6.5 ms. White acceleration noise of PSD q on that
  // first-order velocity gives a velocity variance q T / 2 = q / (2 |a1|); to cover a flow of RMS
  // sigma_f it needs q = 2 |a1| sigma_f^2. sigma_f is the scenario's nominal flow (a bench knows its
  // vessel): eq. 29/30 has RMS v0 sqrt(1 + A^2 / 2), constant flow v0.
  const double pulse = cell.flow == control::FlowKind::kConstant ? 0.0 : c.sim.flow.pulse_amplitude;
  const double sigma_f = cell.flow_mean_mps * std::sqrt(1.0 + 0.5 * pulse * pulse);
  k.accel_noise_psd += 2.0 * std::abs(k.plant.a1) * sigma_f * sigma_f;
  // The unmodelled flow still biases the innovations: even the gate of 100 rejects the tracker and the
  // filter is declared diverged within the first second. The widest gate lets it run.
  k.gate_nis = 1e3;
}

// The law, the estimator and its flow knowledge of the variant.
void set_variant(firmware::Scenario& c, const Cell& cell, Variant v) {
  auto& k = c.kalman;
  c.law.law = control::ControlLawKind::kGlc;
  switch (v) {
    case Variant::kTruth:
      c.estimator = firmware::EstimatorKind::kTruth;
      c.flow_knowledge = firmware::FlowKnowledge::kKnown;
      break;
    case Variant::kEkfFlow:
    case Variant::kPid:
      c.estimator = firmware::EstimatorKind::kKalman;
      c.flow_knowledge = firmware::FlowKnowledge::kEstimate;
      k.flow_model = control::estimation::FlowModel::kPeriodic;
      if (v == Variant::kPid) c.law.law = control::ControlLawKind::kPid;
      break;
    case Variant::kEkfZeroFlow:
      c.estimator = firmware::EstimatorKind::kKalman;
      c.flow_knowledge = firmware::FlowKnowledge::kZero;
      k.flow_model = control::estimation::FlowModel::kZero;
      tune_for_unmodelled_flow(c, cell);
      break;
  }
}

}  // namespace

firmware::Scenario configure(const firmware::Scenario& base, const Cell& cell, Variant v) {
  if (base.axes != cell.axes) throw std::runtime_error("compare: base configuration has the wrong axis count");
  firmware::Scenario c = base;
  set_tracker_and_flow(c, cell);
  tune_to_tracker(c, cell);
  set_variant(c, cell, v);
  apply_health_limits(c);
  if (c.law.law == control::ControlLawKind::kPid && !(c.law.pid.kp_tpm_per_m > 0.0))
    throw std::runtime_error("compare: no PID gains could be derived for " + base.file);
  if (auto err = c.kalman.validate()) throw std::runtime_error("compare: " + err->message());
  return c;
}

std::pair<double, double> Consistency::band(long n, int dof) {
  if (n <= 0 || dof <= 0) return {0.0, 0.0};
  const double k = static_cast<double>(n) * dof;
  return {control::chi_square_quantile(k, -1.96) / static_cast<double>(n),
          control::chi_square_quantile(k, 1.96) / static_cast<double>(n)};
}

void Consistency::merge(const Consistency& o) {
  seeds += o.seeds;
  dof = o.dof;
  nis_frames += o.nis_frames;
  nis_sum += o.nis_sum;
  nees_samples += o.nees_samples;
  nees_sum += o.nees_sum;
}

namespace {

// One run of cfg, summing the filter's consistency into c. NIS: of every frame the filter accepted (its
// count rose in the cycle), chi-square(axes) for a filter whose innovations are white with the variance
// it computes; a frame's NIS is the filter's own (prior_nis over the axes). NEES: of the position, the
// marginal of the filter's state, (y^ - y)^2 / sigma^2 summed over the axes against the plant's truth,
// chi-square(axes) when the filter's position 1-sigma describes its error. Consecutive cycles' errors are
// correlated, so the NEES is sampled once every kNeesSpacingS: the position error of these filters
// decorrelates within a few tenths of a second (the flow states' time constant at the shipped random
// walks, docs/estimator.md), so the samples are near independent, as the band assumes. The truth has no
// process noise, so the filter's own process noise can only lower both means: a cell under its band is
// conservative, one above it overconfident.
firmware::RunSummary run_summed(const firmware::Scenario& cfg, Consistency& c) {
  const auto spacing_ns = static_cast<std::int64_t>(std::llround(kNeesSpacingS * 1e9));
  const auto settle_ns = static_cast<std::int64_t>(std::llround(kSettleS * 1e9));
  std::uint32_t accepted = 0;
  c.seeds += 1;
  c.dof = cfg.axes;
  return firmware::run_simulation(cfg, [&](const firmware::LogRow& row) {
    const hal::TelemetryRecord& t = row.record;
    const bool new_frame = t.estimator_accepted > accepted;
    accepted = t.estimator_accepted;
    if (t.t_ns < settle_ns || !row.truth) return;
    if (new_frame) {
      c.nis_sum += t.estimator_nis;
      ++c.nis_frames;
    }
    if (t.t_ns % spacing_ns != 0) return;
    double nees = 0.0;
    for (int a = 0; a < cfg.axes; ++a) {
      const double sigma = t.estimator_position_sigma_m(a);
      if (!(sigma > 0.0)) return;
      const double e = t.y_m(a) - row.truth->position_m(a);
      nees += e * e / (sigma * sigma);
    }
    c.nees_sum += nees;
    ++c.nees_samples;
  });
}

bool kalman(Variant v) { return v != Variant::kTruth; }

}  // namespace

Result run_cell(const firmware::Scenario& base, const Cell& cell, Variant v) {
  const firmware::Scenario cfg = configure(base, cell, v);
  Result r;
  r.cell = cell;
  r.variant = v;
  if (kalman(v)) {
    r.summary = run_summed(cfg, r.consistency);
  } else {
    r.summary = firmware::run_simulation(cfg);
  }
  r.closed_loop_s = static_cast<double>(r.summary.cycles) * cfg.period_s();
  r.time_at_cap_s = r.summary.saturated_fraction * r.closed_loop_s;
  r.faulted = r.summary.fault_flags != 0;
  // Variant (b)'s consistency over more noise seeds of the tracker (the plant and the operator the same).
  if (v == Variant::kEkfFlow) {
    for (int seed = 2; seed <= kConsistencySeeds; ++seed) {
      firmware::Scenario other = cfg;
      other.sim.sensor.seed = cfg.sim.sensor.seed + static_cast<std::uint64_t>(seed - 1);
      run_summed(other, r.consistency);
    }
  }
  return r;
}

Result trace_cell(const firmware::Scenario& base, const Cell& cell, Variant v, const std::string& path) {
  const firmware::Scenario cfg = configure(base, cell, v);
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "t_s,y_true_m,yd_m,yhat_m,v_true_mps,vhat_mps,vf_true_mps,vfhat_mps,u_tpm,state,faults\n");
  Result r;
  r.cell = cell;
  r.variant = v;
  r.summary = firmware::run_simulation(cfg, [f](const firmware::LogRow& s) {
    const hal::TelemetryRecord& t = s.record;
    std::fprintf(f, "%.4f,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%u\n", control::to_seconds(t.t_ns),
                 s.truth->position_m[0], t.yd_m[0], t.y_m[0], s.truth->velocity_mps[0], t.vhat_mps[0], s.truth->flow_mps[0],
                 t.vfhat_mps[0], t.u_tpm[0], static_cast<int>(t.state), t.fault_flags);
  });
  std::fclose(f);
  r.closed_loop_s = static_cast<double>(r.summary.cycles) * cfg.period_s();
  r.time_at_cap_s = r.summary.saturated_fraction * r.closed_loop_s;
  r.faulted = r.summary.fault_flags != 0;
  return r;
}

namespace {

// Runs job(0) .. job(jobs - 1) on `workers` threads (the caller's among them), each index once; an
// exception of a job is kept and the first one rethrown once all have run.
void run_jobs(std::size_t jobs, int workers, const std::function<void(std::size_t)>& job) {
  std::vector<std::string> errors(jobs);
  std::atomic<std::size_t> next{0};
  auto work = [&]() {
    for (std::size_t j = next.fetch_add(1); j < jobs; j = next.fetch_add(1)) {
      try {
        job(j);
      } catch (const std::exception& e) {
        errors[j] = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < std::max(1, workers); ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (!e.empty()) throw std::runtime_error(e);
}

}  // namespace

std::vector<Result> run_matrix(const firmware::Scenario& base1d, const firmware::Scenario& base2d,
                               const std::vector<Cell>& cells, int workers) {
  std::vector<Result> results(cells.size() * kVariantCount);
  run_jobs(results.size(), workers, [&](std::size_t j) {
    const Cell& cell = cells[j / kVariantCount];
    results[j] = run_cell(cell.axes == 1 ? base1d : base2d, cell, kVariants[j % kVariantCount]);
  });
  return results;
}

namespace {

bool same(const Cell& a, const Cell& b) {
  return a.axes == b.axes && a.tracker_rate_hz == b.tracker_rate_hz && a.latency_s == b.latency_s &&
         a.noise_sigma_m == b.noise_sigma_m && a.flow == b.flow && a.flow_mean_mps == b.flow_mean_mps;
}

std::string describe(const Cell& c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%dD %.0f Hz %.0f ms %.0f um %s", c.axes, c.tracker_rate_hz, 1e3 * c.latency_s,
                1e6 * c.noise_sigma_m, flow_name(c.flow));
  return buf;
}

}  // namespace

const Result* find(const std::vector<Result>& results, const Cell& cell, Variant v) {
  for (const auto& r : results)
    if (r.variant == v && same(r.cell, cell)) return &r;
  return nullptr;
}

Verdict headline_verdict(const std::vector<Result>& results, int axes) {
  const Cell cell = headline_cell(axes);
  const Result* glc = find(results, cell, Variant::kEkfFlow);
  const Result* pid = find(results, cell, Variant::kPid);
  Verdict v;
  if (!glc || !pid) {
    v.line = "FAIL target 1 (" + describe(cell) + "): cell not run";
    return v;
  }
  const double g = glc->summary.rms_error_m;
  const double p = pid->summary.rms_error_m;
  const double ratio = g > 0.0 ? p / g : 0.0;
  v.pass = !glc->faulted && !pid->faulted && g <= 25e-6 && ratio >= 3.0;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%s target 1 (%s): GLC+EKF RMS %.1f um (target <= 25 um), PID RMS %.1f um, PID/GLC = %.2f "
                "(target >= 3)%s",
                v.pass ? "PASS" : "FAIL", describe(cell).c_str(), 1e6 * g, 1e6 * p, ratio,
                (glc->faulted || pid->faulted) ? "; a run faulted" : "");
  v.line = buf;
  return v;
}

Verdict flow_estimation_verdict(const std::vector<Result>& results) {
  int cells = 0;
  int misses = 0;
  double worst_ratio = 0.0;
  std::string missed;
  for (const auto& r : results) {
    if (r.variant != Variant::kEkfFlow) continue;
    const Result* zero = find(results, r.cell, Variant::kEkfZeroFlow);
    if (!zero) continue;
    ++cells;
    const double ratio = zero->summary.rms_error_m > 0.0 ? r.summary.rms_error_m / zero->summary.rms_error_m : 0.0;
    worst_ratio = std::max(worst_ratio, ratio);
    if (r.faulted || r.summary.rms_error_m > zero->summary.rms_error_m) {
      ++misses;
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s%s (%.1f vs %.1f um%s)", missed.empty() ? "" : "; ", describe(r.cell).c_str(),
                    1e6 * r.summary.rms_error_m, 1e6 * zero->summary.rms_error_m, r.faulted ? ", faulted" : "");
      missed += buf;
    }
  }
  Verdict v;
  v.pass = cells > 0 && misses == 0;
  char buf[300];
  std::snprintf(buf, sizeof buf,
                "%s target 2: EKF with flow estimation no worse (RMS) than with the flow assumed zero in %d of %d "
                "cells; largest RMS ratio estimate/zero %.3f",
                v.pass ? "PASS" : "FAIL", cells - misses, cells, worst_ratio);
  v.line = buf;
  if (misses > 0) v.line += "; missed: " + missed;
  return v;
}

std::string observations(const std::vector<Result>& results) {
  int cells = 0;
  int pid_better = 0;
  int glc_under_25 = 0;
  for (const auto& r : results) {
    if (r.variant != Variant::kEkfFlow) continue;
    ++cells;
    if (r.summary.rms_error_m <= 25e-6 && !r.faulted) ++glc_under_25;
    if (const Result* q = find(results, r.cell, Variant::kPid))
      if (q->summary.rms_error_m < r.summary.rms_error_m) ++pid_better;
  }
  char buf[240];
  std::snprintf(buf, sizeof buf,
                "observation: GLC + EKF is within 25 um RMS in %d of %d cells; the PID baseline has a lower RMS "
                "than GLC + EKF in %d of %d cells",
                glc_under_25, cells, pid_better, cells);
  return buf;
}


const char* heart_variant_name(HeartVariant v) {
  switch (v) {
    case HeartVariant::kTracked: return "ekf";
    case HeartVariant::kKnown: return "ekf-known-rate";
    case HeartVariant::kPid: return "pid";
  }
  return "?";
}

const char* heart_variant_description(HeartVariant v) {
  switch (v) {
    case HeartVariant::kTracked: return "GLC, EKF tracking the heart rate from its prior 1.0 Hz (as shipped)";
    case HeartVariant::kKnown: return "GLC, the same EKF handed the true heart rate every cycle";
    case HeartVariant::kPid: return "PID baseline, EKF tracking the heart rate for its velocity";
  }
  return "?";
}

std::vector<HeartCell> heart_cells() {
  return {{0.8, 0.8}, {1.0, 1.0}, {1.4, 1.4}, {2.0, 2.0}, {0.8, 0.96}, {1.2, 1.44}, {1.5, 1.2}, {2.0, 1.6}};
}

firmware::Scenario configure_heart(const firmware::Scenario& base1d, const HeartCell& cell, HeartVariant v) {
  if (base1d.axes != 1) throw std::runtime_error("compare: the heart-rate table runs on the 1-axis scenario");
  firmware::Scenario c = configure(base1d, headline_cell(1), v == HeartVariant::kPid ? Variant::kPid : Variant::kEkfFlow);
  control::FlowProfile& f = c.sim.flow;
  // Eq. 29's form with two harmonics of the heart rate, the fundamental at 0.9 v0 and the second at 0.4 v0
  // (phase 0.5 rad; the estimator's unit tests use the same ratio): peak at most 3 mm/s (1 + 0.9 + 0.4) =
  // 6.9 mm/s, within the cap with the joystick's 2 mm/s on top (about 9.2e-3 T/m at 7.05 mm/s, docs/physics.md
  // section 4), so every run can be tracked.
  f.pulse_amplitude = 0.9;
  f.harmonic_amplitude = {0.4, 0.0, 0.0, 0.0};
  f.harmonic_phase_rad = {0.5, 0.0, 0.0, 0.0};
  f.pulse_frequency_hz = cell.start_hz;
  f.rate_drift_hz_per_s = (cell.end_hz - cell.start_hz) / c.sim.duration_s;
  // The estimator as shipped, with the harmonics it can model (the fundamental and the second), from
  // the prior 1.0 Hz in [0.8, 2.0] Hz.
  auto& k = c.kalman;
  k.harmonics = control::estimation::kMaxHarmonics;
  k.heart_rate_hz = 1.0;
  c.sim.heart_rate_known = v == HeartVariant::kKnown;
  if (auto err = k.validate()) throw std::runtime_error("compare: " + err->message());
  return c;
}

std::vector<HeartResult> run_heart_matrix(const firmware::Scenario& base1d, const std::vector<HeartCell>& cells,
                                          int workers) {
  std::vector<HeartResult> results(cells.size() * kHeartVariantCount);
  run_jobs(results.size(), workers, [&](std::size_t j) {
    HeartResult& r = results[j];
    r.cell = cells[j / kHeartVariantCount];
    r.variant = kHeartVariants[j % kHeartVariantCount];
    r.summary = firmware::run_simulation(configure_heart(base1d, r.cell, r.variant));
    r.faulted = r.summary.fault_flags != 0;
  });
  return results;
}

const HeartResult* find(const std::vector<HeartResult>& results, const HeartCell& cell, HeartVariant v) {
  for (const auto& r : results)
    if (r.variant == v && r.cell.start_hz == cell.start_hz && r.cell.end_hz == cell.end_hz) return &r;
  return nullptr;
}

Verdict heart_rate_verdict(const std::vector<HeartResult>& results) {
  int cells = 0, misses = 0;
  double worst = 0.0;
  std::string missed;
  for (const auto& r : results) {
    if (r.variant != HeartVariant::kTracked) continue;
    const HeartResult* known = find(results, r.cell, HeartVariant::kKnown);
    if (!known) continue;
    ++cells;
    const double ratio = known->summary.rms_error_m > 0.0 ? r.summary.rms_error_m / known->summary.rms_error_m : 0.0;
    worst = std::max(worst, ratio);
    const bool ok = !r.faulted && r.summary.verdict == firmware::Verdict::kTracked && ratio <= 1.5;
    if (!ok) {
      ++misses;
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s%.2f -> %.2f Hz (ratio %.2f, %s)", missed.empty() ? "" : "; ", r.cell.start_hz,
                    r.cell.end_hz, ratio, firmware::to_string(r.summary.verdict));
      missed += buf;
    }
  }
  Verdict v;
  v.pass = cells > 0 && misses == 0;
  char buf[300];
  std::snprintf(buf, sizeof buf,
                "%s heart rate: the tracked rate's RMS within 1.5x of the known rate's, no fault and the verdict "
                "tracked in %d of %d cells; largest ratio %.2f",
                v.pass ? "PASS" : "FAIL", cells - misses, cells, worst);
  v.line = buf;
  if (misses > 0) v.line += "; missed: " + missed;
  return v;
}

std::string consistency_observation(const std::vector<Result>& results) {
  int cells = 0, nis_in = 0, nees_in = 0, nis_under = 0, nees_under = 0;
  for (const auto& r : results) {
    if (r.variant != Variant::kEkfFlow) continue;
    const Consistency& c = r.consistency;
    ++cells;
    const auto [nis_lo, nis_hi] = Consistency::band(c.nis_frames, c.dof);
    const auto [nees_lo, nees_hi] = Consistency::band(c.nees_samples, c.dof);
    nis_in += c.nis_mean() >= nis_lo && c.nis_mean() <= nis_hi;
    nees_in += c.nees_mean() >= nees_lo && c.nees_mean() <= nees_hi;
    nis_under += c.nis_mean() < nis_lo;
    nees_under += c.nees_mean() < nees_lo;
  }
  char buf[300];
  std::snprintf(buf, sizeof buf,
                "observation: the EKF of (b) over %d tracker seeds: mean NIS in its 95 %% band in %d of %d cells "
                "(%d under it), mean position NEES in %d of %d (%d under it)",
                kConsistencySeeds, nis_in, cells, nis_under, nees_in, cells, nees_under);
  return buf;
}

}  // namespace ema::compare
