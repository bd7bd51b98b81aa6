#include "tools/emactl/coil_commands.hpp"

#include "tools/emactl/coil_probe.hpp"

#include <cstdio>
#include <iostream>
#include <sstream>

namespace ema::tools::emactl {

namespace {

std::string channel_text(const std::optional<ChannelId>& c) {
  if (!c) return "-";
  return std::to_string(c->node_id) + "/" + std::to_string(c->channel);
}

std::string step_json(const StepResponse& s) {
  std::ostringstream o;
  o << "{\"rise_time_s\": " << (s.rise_time_s ? json_number(*s.rise_time_s) : "null")
    << ", \"resolution_s\": " << json_number(s.resolution_s) << ", \"overshoot\": " << json_number(s.overshoot)
    << ", \"steady_error_a\": " << json_number(s.steady_error_a) << ", \"final_a\": " << json_number(s.final_a)
    << ", \"samples\": " << s.samples << "}";
  return o.str();
}

std::string step_text(const StepResponse& s) {
  char buf[200];
  if (s.rise_time_s)
    std::snprintf(buf, sizeof buf, "rise %.1f ms (status every %.1f ms), overshoot %.1f %%, steady error %+.3f A",
                  *s.rise_time_s * 1e3, s.resolution_s * 1e3, s.overshoot * 100, s.steady_error_a);
  else
    std::snprintf(buf, sizeof buf, "rise not reached, steady error %+.3f A", s.steady_error_a);
  return buf;
}

std::string result_json(const CoilProbeResult& r, const CoilDiagnosis& d) {
  std::ostringstream o;
  o << "{\"coil\": " << r.coil << ", \"current_a\": " << json_number(r.current_a) << ", \"verdict\": "
    << json_string(to_string(d.verdict)) << ", \"configured\": [" << int(d.configured.node_id) << ", "
    << int(d.configured.channel) << "], \"observed\": ";
  if (d.observed) o << "[" << int(d.observed->node_id) << ", " << int(d.observed->channel) << "]";
  else o << "null";
  o << ", \"ratio\": " << json_number(d.ratio) << ", \"swapped_with\": " << d.swapped_with
    << ", \"step\": " << step_json(r.step) << ", \"temperature_rise_c\": " << json_number(r.temperature_rise_c)
    << ", \"failed_check\": " << json_string(r.failure) << ", \"text\": " << json_string(d.text) << "}";
  return o.str();
}

struct Run {
  std::vector<CoilProbeResult> results;
  std::vector<CoilDiagnosis> diagnosis;
  std::string refused;    ///< start() refused
  std::string stopped;    ///< a safety stop ended the run
  double max_commanded_a = 0.0;
};

Run run_coils(const Context& ctx, const std::vector<int>& coils, const CoilTestOptions& o) {
  Run run;
  BusSession bus(ctx.cfg.can.link, ctx.interface_name);
  Energizer e(bus, ctx.cfg, o.limits);
  if (auto err = e.start()) {
    run.refused = *err;
    return run;
  }
  CoilProbeTiming timing;
  timing.hold_s = o.duration_s;
  std::vector<CoilObservation> obs;
  for (const int c : coils) {
    CoilProbeResult r = probe_coil(e, bus, ctx.cfg.can.link, c, o.current_a, timing);
    obs.push_back(r.observation);
    const bool safety = r.safety_stop;
    if (safety) run.stopped = r.failure;
    run.results.push_back(std::move(r));
    if (safety) break;
  }
  e.stop();
  for (int j = 0; j < e.max_commanded_a().size(); ++j) run.max_commanded_a = std::max(run.max_commanded_a, e.max_commanded_a()[j]);
  std::vector<ChannelId> configured;
  for (const auto& cc : ctx.cfg.can.link.coils) configured.push_back({cc.node_id, cc.channel});
  run.diagnosis = diagnose_wiring(obs, configured);
  return run;
}

int report(const Context& ctx, const Run& run, bool wiring) {
  bool pass = run.refused.empty() && run.stopped.empty() && !run.results.empty();
  for (std::size_t i = 0; i < run.results.size(); ++i)
    pass = pass && run.diagnosis[i].verdict == WiringVerdict::kOk && !run.results[i].failed_check;
  std::ostringstream s;
  if (ctx.json) {
    s << "{\"command\": " << json_string(wiring ? "wiring-check" : "coil-test") << ", \"refused\": "
      << json_string(run.refused) << ", \"stopped\": " << json_string(run.stopped)
      << ", \"max_commanded_a\": " << json_number(run.max_commanded_a) << ", \"coils\": [";
    for (std::size_t i = 0; i < run.results.size(); ++i)
      s << (i ? ", " : "") << result_json(run.results[i], run.diagnosis[i]);
    s << "], \"pass\": " << (pass ? "true" : "false") << "}\n";
  } else {
    if (!run.refused.empty()) s << "refused: " << run.refused << "\n";
    if (!run.results.empty())
      s << "coil  configured  observed  ratio   verdict    step response; temperature rise\n";
    for (std::size_t i = 0; i < run.results.size(); ++i) {
      const auto& r = run.results[i];
      const auto& d = run.diagnosis[i];
      char buf[300];
      // The step figures mean something only where one channel followed the setpoint for the whole hold.
      const bool figures = !r.failed_check && (d.verdict == WiringVerdict::kOk || d.verdict == WiringVerdict::kInverted);
      std::snprintf(buf, sizeof buf, "%4d  %-10s  %-8s  %+5.2f   %-9s  %s; %+d degC\n", r.coil,
                    channel_text(d.configured).c_str(), channel_text(d.observed).c_str(), d.ratio,
                    to_string(d.verdict), figures ? step_text(r.step).c_str() : "-",
                    static_cast<int>(r.temperature_rise_c));
      s << buf;
    }
    for (std::size_t i = 0; i < run.results.size(); ++i) {
      if (run.diagnosis[i].verdict != WiringVerdict::kOk) s << "FAIL  " << run.diagnosis[i].text << "\n";
      if (run.results[i].failed_check) s << "FAIL  coil " << run.results[i].coil << ": check failed, de-energized at once: "
                                         << run.results[i].failure << "\n";
    }
    if (!run.stopped.empty()) s << "stopped: " << run.stopped << "; zero setpoints, then NMT stop\n";
    char buf[120];
    std::snprintf(buf, sizeof buf, "largest setpoint commanded: %.3f A\n", run.max_commanded_a);
    s << buf << (pass ? "pass\n" : "fail\n");
  }
  std::cout << s.str();
  if (stop_requested()) return exit_status::kInterrupted;
  if (!run.refused.empty() || !run.stopped.empty()) return exit_status::kSafety;
  return pass ? exit_status::kOk : exit_status::kCheckFailed;
}

}  // namespace

int run_coil_test(const Context& ctx, const CoilTestOptions& o) {
  return report(ctx, run_coils(ctx, {o.coil}, o), false);
}

int run_wiring_check(const Context& ctx, const CoilTestOptions& o) {
  std::vector<int> coils;
  for (int j = 0; j < static_cast<int>(ctx.cfg.can.link.coils.size()); ++j) coils.push_back(j);
  return report(ctx, run_coils(ctx, coils, o), true);
}

}  // namespace ema::tools::emactl
