#include "tools/compare/matrix.hpp"

#include "control/estimation/health_limits.hpp"
#include "firmware/sim/sim_session.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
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
  // The innovation gate is a tuning, set here as a configuration sets estimator.gate_nis: eq. 30 halves
  // the flow in one step at 12 s. The flow random walk cannot follow a step, so the innovations of the
  // next frames exceed the 99.9 % chi-square gate (10.8 for one axis), the filter rejects the truth five
  // times in a row and declares itself diverged. A gate of 100 (a 10-sigma innovation) lets it take the
  // step; the simulated tracker has no outliers to gate. Raising the flow noise instead also takes the
  // step but costs 10-20 % RMS on every other cell.
  k.gate_nis = 100.0;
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

Result run_cell(const firmware::Scenario& base, const Cell& cell, Variant v) {
  const firmware::Scenario cfg = configure(base, cell, v);
  Result r;
  r.cell = cell;
  r.variant = v;
  r.summary = firmware::run_simulation(cfg);
  r.closed_loop_s = static_cast<double>(r.summary.cycles) * cfg.period_s();
  r.time_at_cap_s = r.summary.saturated_fraction * r.closed_loop_s;
  r.faulted = r.summary.fault_flags != 0;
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

std::vector<Result> run_matrix(const firmware::Scenario& base1d, const firmware::Scenario& base2d,
                               const std::vector<Cell>& cells, int workers) {
  const std::size_t jobs = cells.size() * kVariantCount;
  std::vector<Result> results(jobs);
  std::vector<std::string> errors(jobs);
  std::atomic<std::size_t> next{0};
  auto work = [&]() {
    for (std::size_t j = next.fetch_add(1); j < jobs; j = next.fetch_add(1)) {
      const Cell& cell = cells[j / kVariantCount];
      const Variant v = kVariants[j % kVariantCount];
      try {
        results[j] = run_cell(cell.axes == 1 ? base1d : base2d, cell, v);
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

}  // namespace ema::compare
