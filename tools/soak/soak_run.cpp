#include "tools/soak/soak_run.hpp"

#include "firmware/csv_log.hpp"
#include "firmware/sim/scenario.hpp"
#include "firmware/supervisor.hpp"
#include "firmware/system_check/sysfs.hpp"
#include "tools/soak/csv_check.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

#include <unistd.h>

namespace ema::soak {

long resident_kb() {
  const auto rss = firmware::system_check::status_field("", "/proc/self/status", "VmRSS");  // "5784 kB"
  return rss ? std::strtol(rss->c_str(), nullptr, 10) : 0;
}

namespace {

struct SegmentResult {
  std::int64_t cycles = 0;
  std::optional<Violation> violation;
};

/// One segment: the scheduled scenario run cycle by cycle, each cycle checked, the CSV then re-read.
SegmentResult run_segment(const firmware::Scenario& sc, const SegmentPlan& plan, const std::string& csv_path,
                          const SoakOptions& o, SoakReport& report) {
  SegmentResult out;
  CycleChecker checker(sc, plan);
  {
    firmware::CsvLog log(csv_path, sc.axes, static_cast<int>(sc.actuation.cols()));
    firmware::LogRow last;
    firmware::SimSession session(sc, [&](const firmware::LogRow& row) {
      log.write(row);
      last = row;
    }, o.relay);
    const auto cycles = static_cast<std::int64_t>(std::llround(sc.sim.duration_s * sc.rate_hz)) + 1;
    for (std::int64_t k = 0; k < cycles && !out.violation; ++k) {
      session.step();
      out.violation = checker.check(last, session.drivers().delivered_current_a());
    }
    if (!out.violation) out.violation = checker.finish();
    log.close();
    out.cycles = checker.cycles();
  }
  report.cycles += static_cast<std::uint64_t>(checker.cycles());
  report.resets += checker.resets();
  report.rearms += checker.rearms();
  accumulate(report.kinds, checker.stats());
  if (!out.violation) {
    CsvExpectation e;
    e.rows = checker.cycles();
    e.period_s = sc.period_s();
    e.axes = sc.axes;
    e.coils = static_cast<int>(sc.actuation.cols());
    e.vhat_exempt = &checker.vhat_exempt();
    e.uraw_exempt = &checker.uraw_exempt();
    out.violation = check_csv(csv_path, e);
    ++report.csv_files;
    if (!out.violation) report.csv_rows += static_cast<std::uint64_t>(e.rows);
  }
  if (!out.violation) std::filesystem::remove(csv_path);  // a failing segment's log is kept to look at
  return out;
}

}  // namespace

SoakReport run_soak(const SoakOptions& o) {
  SoakReport report;
  std::vector<firmware::Scenario> scenarios;
  for (const std::string& path : o.scenarios) scenarios.push_back(firmware::load_scenario(path));
  if (scenarios.empty()) return report;
  const auto wall_start = std::chrono::steady_clock::now();
  const double total_s = o.hours * 3600.0;
  const double reference_s = std::min(o.memory_reference_h * 3600.0, 0.5 * total_s);
  std::mt19937_64 rng(o.seed);
  double next_progress_s = 3600.0;
  while (report.simulated_s < total_s) {
    if (o.stop && o.stop->load()) {
      report.interrupted = true;
      break;
    }
    const std::size_t which = report.segments % scenarios.size();
    const SegmentPlan plan = plan_segment(rng, scenarios[which], o.kinds);
    firmware::Scenario sc = scheduled(scenarios[which], plan);
    sc.sim.sensor.seed = rng() % (1u << 30);  // the tracker's noise differs from segment to segment
    const std::string csv_path = o.csv_dir + "/soak-" + std::to_string(::getpid()) + "-segment-" +
                                 std::to_string(report.segments) + ".csv";
    const SegmentResult seg = run_segment(sc, plan, csv_path, o, report);
    ++report.segments;
    if (seg.violation) {
      report.violation = seg.violation;
      report.where = "segment " + std::to_string(report.segments - 1) + " (" + o.scenarios[which] +
                     ", tracker seed " + std::to_string(sc.sim.sensor.seed) + ", starting at simulated " +
                     std::to_string(report.simulated_s) + " s)";
      report.simulated_s += static_cast<double>(seg.cycles) * sc.period_s();
      break;
    }
    report.simulated_s += static_cast<double>(seg.cycles) * sc.period_s();
    // The reference waits for every scenario to have run once: a scenario's first session sizes the
    // heap for it, so a run that starts another one after the reference would grow by that alone.
    if (report.rss_reference_kb == 0 && report.simulated_s >= reference_s && report.segments >= scenarios.size() &&
        report.simulated_s < total_s) {
      report.rss_reference_kb = resident_kb();
      report.rss_reference_at_s = report.simulated_s;
    }
    if (o.progress && report.simulated_s >= next_progress_s) {
      char line[160];
      std::snprintf(line, sizeof line, "%.2f simulated h, %llu segments, %.0f s wall, VmRSS %ld kB",
                    report.simulated_s / 3600.0, static_cast<unsigned long long>(report.segments),
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count(), resident_kb());
      o.progress(line);
      next_progress_s += 3600.0;
    }
  }
  report.rss_end_kb = resident_kb();
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!report.violation && report.rss_reference_kb > 0) {
    const double change = static_cast<double>(report.rss_end_kb - report.rss_reference_kb) /
                          static_cast<double>(report.rss_reference_kb);
    if (std::abs(change) > o.memory_tolerance) {
      char what[200];
      std::snprintf(what, sizeof what, "VmRSS %ld kB at the end, %ld kB after %.0f simulated s: %+.2f %%, allowed %.2f %%",
                    report.rss_end_kb, report.rss_reference_kb, report.rss_reference_at_s, 100.0 * change,
                    100.0 * o.memory_tolerance);
      report.violation = Violation{"memory", -1, report.simulated_s, what};
      report.where = "the whole run";
    }
  }
  return report;
}

std::string format_report(const SoakReport& r, const SoakOptions& o) {
  std::ostringstream s;
  char buf[512];
  std::snprintf(buf, sizeof buf, "soak: %.3f simulated h in %.1f s wall (%.0fx real time), seed %llu%s\n",
                r.simulated_s / 3600.0, r.wall_s, r.wall_s > 0 ? r.simulated_s / r.wall_s : 0.0,
                static_cast<unsigned long long>(o.seed), r.interrupted ? ", interrupted before the hours asked" : "");
  s << buf;
  s << "scenarios in turn:";
  for (const std::string& p : o.scenarios) s << " " << std::filesystem::path(p).filename().string();
  s << "\n";
  std::snprintf(buf, sizeof buf, "segments %llu, cycles checked %llu, CSV files re-read %llu (%llu rows), resets %llu, re-arms %llu\n",
                static_cast<unsigned long long>(r.segments), static_cast<unsigned long long>(r.cycles),
                static_cast<unsigned long long>(r.csv_files), static_cast<unsigned long long>(r.csv_rows),
                static_cast<unsigned long long>(r.resets), static_cast<unsigned long long>(r.rearms));
  s << buf;
  if (r.rss_reference_kb > 0)
    std::snprintf(buf, sizeof buf, "VmRSS %ld kB after %.2f simulated h, %ld kB at the end\n", r.rss_reference_kb,
                  r.rss_reference_at_s / 3600.0, r.rss_end_kb);
  else
    std::snprintf(buf, sizeof buf, "VmRSS %ld kB at the end; memory not judged: the run ended before a segment "
                  "after every scenario had run once and the reference time\n", r.rss_end_kb);
  s << buf;
  std::snprintf(buf, sizeof buf, "%-24s %10s %10s %12s %12s %10s  %s\n", "fault kind", "injected", "detected",
                "min [ms]", "max [ms]", "bound [ms]", "latched while injected");
  s << buf;
  for (std::size_t i = 0; i < r.kinds.size(); ++i) {
    const KindStats& k = r.kinds[i];
    const Reaction reacts = reaction(kAllFaultKinds[i]);
    char bits[256];
    firmware::describe_faults(k.latched_bits, bits, sizeof bits);
    std::snprintf(buf, sizeof buf, "%-24s %10llu %10llu %12.3f %12.3f %10.3f  %s%s\n", to_string(kAllFaultKinds[i]),
                  static_cast<unsigned long long>(k.injections), static_cast<unsigned long long>(k.detections),
                  1e3 * k.min_detect_s, 1e3 * k.max_detect_s, 1e3 * k.bound_s, bits,
                  reacts == Reaction::kHold ? " (hold)" : "");
    s << buf;
  }
  if (r.violation) {
    const Violation& v = *r.violation;
    s << "FAILED: invariant \"" << v.invariant << "\" violated in " << r.where;
    if (v.cycle >= 0) {
      std::snprintf(buf, sizeof buf, " at cycle %lld, t = %.3f s", static_cast<long long>(v.cycle), v.t_s);
      s << buf;
    }
    s << ": " << v.what << "\n";
  } else {
    s << (r.interrupted ? "no violation up to the interruption: every cycle" : "passed: every cycle");
    s << " within the cap and the coils' limits, zero current from the cycle after each "
         "latch, no non-finite value but the injected ones, every fault detected within its bound and the "
         "run tracking again after each reset, every CSV whole, VmRSS within "
      << 100.0 * o.memory_tolerance << " %\n";
  }
  return s.str();
}

}  // namespace ema::soak
