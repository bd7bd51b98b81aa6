#include "tools/emactl/calibrate.hpp"

#include "control/plant.hpp"
#include "drivers/udp/udp_position_source.hpp"
#include "tools/emactl/bus_session.hpp"
#include "tools/emactl/calibration_io.hpp"

#include <cmath>
#include <limits>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

namespace ema::tools::emactl {

Eigen::MatrixXd excitation_patterns(int coils) {
  int order = 1;
  while (order < coils) order *= 2;
  Eigen::MatrixXd h = Eigen::MatrixXd::Ones(1, 1);
  while (h.rows() < order) {
    const Eigen::Index n = h.rows();
    Eigen::MatrixXd next(2 * n, 2 * n);
    next << h, h, h, -h;
    h = next;
  }
  Eigen::MatrixXd p(2 * order, coils);
  for (int k = 0; k < order; ++k) {
    p.row(2 * k) = h.row(k).head(coils);
    p.row(2 * k + 1) = -h.row(k).head(coils);
  }
  return p;
}

Eigen::VectorXd gradient_for_velocity(const control::PlantCoefficients& p, const Eigen::VectorXd& v) {
  // The project's plant model (control/plant.hpp): at a steady velocity a5 u = -drag(v), the drag of the
  // velocity vector (its norm in every component), as the bench's fluid applies it.
  const int axes = static_cast<int>(v.size());
  control::AxisVector w = control::AxisVector::Zero();
  w.head(axes) = v;
  const control::AxisVector d = control::drag_accel(p, w, axes);
  return -d.head(axes) / p.a5;
}

double gradient_per_velocity(const control::PlantCoefficients& p, double v_mps) {
  return -control::drag_accel_slope(p, v_mps) / p.a5;
}

namespace {

struct MotionFit {
  FitInput input;
  std::string error;
  double scale_a = 0.0;
  int samples_min = 0;
};

struct Track {
  std::vector<double> t_s;
  std::vector<Eigen::VectorXd> y_m;
};

/// Least-squares slope of each axis over the samples, and its 1-sigma for position noise sigma_m.
void slope(const Track& tr, double sigma_m, Eigen::VectorXd& v, double& sigma_v) {
  const auto n = static_cast<double>(tr.t_s.size());
  double tm = 0;
  for (double t : tr.t_s) tm += t / n;
  double stt = 0;
  for (double t : tr.t_s) stt += (t - tm) * (t - tm);
  v = Eigen::VectorXd::Zero(tr.y_m.front().size());
  for (std::size_t i = 0; i < tr.t_s.size(); ++i) v += (tr.t_s[i] - tm) * tr.y_m[i] / stt;
  sigma_v = sigma_m / std::sqrt(stt);  // var(slope) = sigma^2 / sum (t - tbar)^2
}

MotionFit fit_from_motion(const Context& ctx, const CalibrateOptions& o, std::string& refused, std::string& stopped) {
  MotionFit m;
  const auto& cfg = ctx.cfg;
  const int coils = static_cast<int>(cfg.actuation.cols()), axes = static_cast<int>(cfg.actuation.rows());
  const double sigma_m = o.tracker_sigma_m > 0 ? o.tracker_sigma_m : cfg.kalman.measurement_sigma_m;
  const Eigen::MatrixXd patterns = excitation_patterns(coils);
  // Scale: inside every coil's commissioning limit, and the configured matrix's gradient inside a share
  // of the cap (the true matrix differs from it; the share is the margin).
  double scale = std::numeric_limits<double>::infinity();
  for (int j = 0; j < coils; ++j) scale = std::min(scale, std::min(o.limits.limit_a, cfg.current_limit_a[j]));
  // The product into a vector of its own: evaluated inside norm(), GCC 12's armhf Release build takes the
  // temporary's fixed-capacity storage for uninitialized (-Wmaybe-uninitialized).
  Eigen::VectorXd gradient_tpm = Eigen::VectorXd::Zero(axes);
  for (Eigen::Index k = 0; k < patterns.rows(); ++k) {
    gradient_tpm.noalias() = cfg.actuation * patterns.row(k).transpose();
    const double g = gradient_tpm.norm();
    if (g > 0) scale = std::min(scale, o.gradient_share * cfg.gradient_cap_tpm / g);
  }
  // A whole number of setpoint counts, so that the currents the fit uses are those the drivers apply.
  scale = std::floor(scale / cfg.can.link.current_scale_a_per_count) * cfg.can.link.current_scale_a_per_count;
  m.scale_a = scale;
  drivers::udp::UdpSourceOptions uo;
  uo.bind_address = cfg.can.position_bind;
  uo.port = cfg.can.position_port;
  uo.axes = axes;
  auto src = drivers::udp::UdpPositionSource::create(uo);
  if (!src.source) {
    m.error = src.error;
    return m;
  }
  BusSession bus(cfg.can.link, ctx.interface_name);
  Energizer e(bus, cfg, o.limits);
  if (auto err = e.start()) {
    refused = *err;
    return m;
  }
  Track track;
  auto poll = [&]() -> std::optional<std::string> {
    while (auto p = src.source->poll())
      if (std::isfinite(p->position_m[0])) {
        track.t_s.push_back(static_cast<double>(p->timestamp_ns) * 1e-9);
        track.y_m.push_back(p->position_m.head(axes));
      }
    return std::nullopt;
  };
  m.input.currents_a.resize(patterns.rows(), coils);
  m.input.gradient_tpm.resize(patterns.rows(), axes);
  m.input.sigma_tpm.resize(patterns.rows());
  m.samples_min = 1 << 30;
  for (Eigen::Index k = 0; k < patterns.rows(); ++k) {
    const control::CoilVector target = patterns.row(k).transpose() * scale;
    // Ramp and settle (the current loops and the robot's velocity, time constant 1/|a1|), then hold.
    const double ramp_s = 2.0 * scale / o.limits.ramp_a_per_s;
    HoldOutcome h = e.hold(target, ramp_s + o.settle_s, poll);
    track = {};
    if (h.ok) h = e.hold(target, o.hold_s, poll);
    if (!h.ok) {
      stopped = h.failure;
      return m;
    }
    if (track.t_s.size() < 3) {
      m.error = "pattern " + std::to_string(k) + ": " + std::to_string(track.t_s.size()) +
                " tracker frames in the hold (datagrams to " + cfg.can.position_bind + ":" +
                std::to_string(cfg.can.position_port) + "?)";
      return m;
    }
    Eigen::VectorXd v;
    double sigma_v = 0;
    slope(track, sigma_m, v, sigma_v);
    m.input.currents_a.row(k) = target.transpose();
    m.input.gradient_tpm.row(k) = gradient_for_velocity(cfg.plant, v).transpose();
    // The gradient figures' 1-sigma: the slope's, through the drag's slope at the speed |v| (along the
    // motion, the largest |du/dv| of the vector drag; drag_accel_slope grows in magnitude with the speed).
    m.input.sigma_tpm[k] = std::abs(gradient_per_velocity(cfg.plant, v.norm())) * sigma_v;
    m.samples_min = std::min<int>(m.samples_min, static_cast<int>(track.t_s.size()));
  }
  e.stop();
  return m;
}

}  // namespace

int run_calibrate(const Context& ctx, const CalibrateOptions& o) {
  const int coils = static_cast<int>(ctx.cfg.actuation.cols()), axes = static_cast<int>(ctx.cfg.actuation.rows());
  std::string refused, stopped, error;
  FitInput input;
  std::string source;
  double scale_a = 0.0;
  if (o.probe_csv) {
    auto f = read_probe_csv(*o.probe_csv, coils, axes, o.probe_sigma_tpm, error);
    if (!f) {
      std::cerr << "emactl calibrate: " << error << "\n";
      return exit_status::kIo;
    }
    input = *f;
    source = "field probe " + *o.probe_csv;
  } else {
    MotionFit m = fit_from_motion(ctx, o, refused, stopped);
    if (!refused.empty() || !stopped.empty()) {
      std::cout << (ctx.json ? "{\"refused\": " + json_string(refused) + ", \"stopped\": " + json_string(stopped) + ", \"pass\": false}\n"
                             : (refused.empty() ? "stopped: " + stopped : "refused: " + refused) + "\n");
      return stop_requested() ? exit_status::kInterrupted : exit_status::kSafety;
    }
    if (!m.error.empty()) {
      std::cerr << "emactl calibrate: " << m.error << "\n";
      return exit_status::kIo;
    }
    input = m.input;
    scale_a = m.scale_a;
    source = "still-phantom motion, " + std::to_string(input.currents_a.rows()) + " patterns at " +
             firmware::number_text(scale_a) + " A";
  }
  const ActuationFit f = fit_actuation(input);
  std::vector<std::string> refusals;
  if (!f.solved) refusals.push_back(f.error);
  else {
    if (f.rank < axes)
      refusals.push_back("rank " + std::to_string(f.rank) + " < " + std::to_string(axes) + " axes: singular values " +
                         firmware::number_text(f.singular_values(f.singular_values.size() - 1)) + " <= threshold " +
                         firmware::number_text(f.singular_threshold) + " T/m/A (the noise's reach)");
    if (!f.residual_explained())
      refusals.push_back("residual not explained by the noise: chi2 " + firmware::number_text(f.chi2) + " > " +
                         firmware::number_text(f.chi2_limit) + " (99.9 % point, " + std::to_string(f.dof) + " dof)");
  }
  const bool pass = refusals.empty();
  std::ostringstream s;
  if (ctx.json) {
    s << "{\"source\": " << json_string(source) << ", \"scale_a\": " << json_number(scale_a);
    if (f.solved)
      s << ", \"actuation_tpm_per_a\": " << matrix_json(f.actuation_tpm_per_a) << ", \"sigma_tpm_per_a\": "
        << matrix_json(f.sigma_tpm_per_a) << ", \"chi2\": " << json_number(f.chi2) << ", \"dof\": " << f.dof
        << ", \"chi2_limit\": " << json_number(f.chi2_limit) << ", \"rank\": " << f.rank
        << ", \"condition\": " << json_number(f.condition) << ", \"singular_threshold\": " << json_number(f.singular_threshold)
        << ", \"residual_rms_tpm\": " << json_number(std::sqrt(f.residual_tpm.squaredNorm() / static_cast<double>(f.residual_tpm.size())));
    s << ", \"refusals\": [";
    for (std::size_t i = 0; i < refusals.size(); ++i) s << (i ? ", " : "") << json_string(refusals[i]);
    s << "], \"pass\": " << (pass ? "true" : "false") << "}\n";
  } else if (f.solved) {
    s << "calibrate: " << source << "\n\nactuation [1e-3 T/m/A] +- 1 sigma\n";
    for (Eigen::Index r = 0; r < f.actuation_tpm_per_a.rows(); ++r) {
      s << "axis " << r << ":";
      for (Eigen::Index c = 0; c < f.actuation_tpm_per_a.cols(); ++c) {
        char buf[48];
        std::snprintf(buf, sizeof buf, " %+.4f+-%.4f", f.actuation_tpm_per_a(r, c) * 1e3, f.sigma_tpm_per_a(r, c) * 1e3);
        s << buf;
      }
      s << "\n";
    }
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "\nresidual rms %.3g T/m, chi2 %.1f for %d dof (99.9 %% point %.1f); rank %d of %d, condition %.2f, "
                  "excitation condition %.2f\n",
                  std::sqrt(f.residual_tpm.squaredNorm() / static_cast<double>(f.residual_tpm.size())), f.chi2, f.dof,
                  f.chi2_limit, f.rank, axes, f.condition, f.excitation_condition);
    s << buf;
  }
  if (!ctx.json) {
    for (const auto& r : refusals) s << "REFUSED  " << r << "\n";
    s << (pass ? "pass\n" : "fail: no [coils] snippet written\n");
  }
  std::cout << s.str();
  if (pass) {
    const std::string snippet = toml_snippet(f, source);
    if (o.output) {
      std::ofstream out(*o.output);
      out << snippet;
      if (!out) {
        std::cerr << "emactl calibrate: cannot write " << *o.output << "\n";
        return exit_status::kIo;
      }
    } else if (!ctx.json) {
      std::cout << "\n" << snippet;
    }
  }
  return pass ? exit_status::kOk : exit_status::kCheckFailed;
}

}  // namespace ema::tools::emactl
