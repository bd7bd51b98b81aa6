// Loop overruns through the real fixed-rate runner (firmware/rt/): the simulated bench is stepped once per
// runner cycle on CLOCK_MONOTONIC, with the default scheduling policy and no memory locking (a shared host,
// not the board), armed and tracking; then a burst of cycles is made to compute far past the period, as a
// stalled loop would. The runner's report reaches the loop the way the CAN wiring forwards it
// (firmware/can/can_session.cpp). Every assertion is on behaviour (which cycle faulted, what it commanded),
// none on a timing figure: the cycles that overran are the runner's own count, so a slow or loaded host
// (qemu-user in a cross build, parallel builds) that makes a normal cycle overrun as well changes which
// cycle must fault, not whether the test passes.
#include "firmware/sim/scenario.hpp"
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/sim/sim_session.hpp"
#include "firmware/supervisor.hpp"
#include "firmware/wiring.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace ema::testing {
namespace {

namespace fs = std::filesystem;
namespace rt = firmware::rt;
using firmware::SupervisorState;

/// The shipped 1-axis scenario with a 200 Hz loop. A 5 ms period is long against a normal cycle (well
/// under 1 ms even in a debug build), so a scheduler hiccup is unlikely to make a normal cycle overrun.
firmware::Scenario scenario_at_200_hz() {
  const fs::path p = fs::temp_directory_path() / ("ema_overrun_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(p) << "include = \"" << EMA_CONFIG_DIR << "/feasible_eq29_1d.toml\"\n"
                   << "[loop]\nrate_hz = 200\n"
                   << "[runtime]\npriority = 0\nlock_memory = false\nhold_cpu_dma_latency = false\n";
  firmware::Scenario cfg = firmware::load_scenario(p.string());
  fs::remove(p);
  return cfg;
}

/// One runner cycle is one step of the session. Cycles [burst_from, burst_from + burst_len) then spin until
/// three periods after their wake-up: the runner measures compute time from the wake-up, so each of them
/// overruns whatever the scheduler does, and by far.
class BurstTask final : public rt::CycleTask {
 public:
  BurstTask(firmware::SimSession& session, std::int64_t period_ns, std::uint64_t burst_from, std::uint64_t burst_len,
            std::uint64_t cycles)
      : session_(session), period_ns_(period_ns), burst_from_(burst_from), burst_len_(burst_len),
        overruns_before_(cycles, 0) {}

  void cycle(const rt::CycleInfo& info) override {
    if (info.index < overruns_before_.size()) overruns_before_[info.index] = info.overruns;
    session_.step();
    if (info.index >= burst_from_ && info.index < burst_from_ + burst_len_)
      while (rt::monotonic_now_ns() < info.now_ns + 3 * period_ns_) {
      }
  }

  void on_overrun_fault(const rt::CycleInfo& info) override {
    session_.loop().report_overrun_fault();
    if (!reported_at_) reported_at_ = info.index;
  }

  /// Index of the cycle at whose end the runner reported its first overrun fault.
  std::optional<std::uint64_t> reported_at() const { return reported_at_; }
  /// The runner's overrun count as each cycle began (its own measure: the cycles before it that overran).
  const std::vector<std::uint64_t>& overruns_before() const { return overruns_before_; }

 private:
  firmware::SimSession& session_;
  std::int64_t period_ns_;
  std::uint64_t burst_from_;
  std::uint64_t burst_len_;
  std::optional<std::uint64_t> reported_at_;
  std::vector<std::uint64_t> overruns_before_;
};

struct BurstRun {
  std::vector<hal::TelemetryRecord> records;  ///< one per runner cycle, by cycle index
  std::optional<std::uint64_t> reported_at;
  std::uint64_t overruns = 0;
  std::uint32_t fault_flags = 0;  ///< latched in the loop at the end
  /// Longest run of consecutive cycles that overran, by the runner's own count: the burst, plus any cycle
  /// next to it that the host happened to delay past the period.
  int longest_overrun_run = 0;
  /// The first cycle that ended a run of overrun_fault_count consecutive overruns, by the same count.
  std::optional<std::uint64_t> limit_reached_at;
};

constexpr std::uint64_t kBurstFrom = 40;  // 200 ms: tracking since the first measurement (cycle 2, 10 ms)
constexpr std::uint64_t kCycles = 60;

BurstRun run_with_burst(const firmware::Scenario& cfg, std::uint64_t burst_len) {
  BurstRun r;
  r.records.reserve(kCycles);
  firmware::SimSession session(cfg, [&r](const firmware::LogRow& s) { r.records.push_back(s.record); });
  BurstTask task(session, firmware::loop_period_ns(cfg), kBurstFrom, burst_len, kCycles);
  rt::RunnerConfig rc;
  rc.period_ns = firmware::loop_period_ns(cfg);
  rc.overrun_fault_count = cfg.supervisor.overrun_fault_count;
  rc.max_cycles = kCycles;
  rc.rt.priority = cfg.runtime.priority;
  rc.rt.lock_memory = cfg.runtime.lock_memory;
  rc.rt.cpu = cfg.runtime.cpu;
  rc.rt.hold_cpu_dma_latency = cfg.runtime.hold_cpu_dma_latency;
  rt::FixedRateRunner runner(rc, task);
  const std::atomic<bool> stop{false};
  runner.run(stop);
  r.reported_at = task.reported_at();
  r.overruns = runner.stats().overruns.load();
  r.fault_flags = session.loop().fault_flags();
  const std::vector<std::uint64_t>& before = task.overruns_before();
  int run_len = 0;
  for (std::uint64_t i = 0; i < kCycles; ++i) {
    const std::uint64_t after = i + 1 < kCycles ? before[i + 1] : r.overruns;
    run_len = after > before[i] ? run_len + 1 : 0;
    r.longest_overrun_run = std::max(r.longest_overrun_run, run_len);
    if (run_len == cfg.supervisor.overrun_fault_count && !r.limit_reached_at) r.limit_reached_at = i;
  }
  return r;
}

/// Armed, tracking and energized up to the burst, with no fault: the fault below comes from the burst.
void expect_tracking_before_burst(const BurstRun& r) {
  ASSERT_GE(r.records.size(), kBurstFrom);
  for (std::uint64_t i = 0; i < kBurstFrom; ++i) ASSERT_EQ(r.records[i].fault_flags, 0u) << "cycle " << i;
  const hal::TelemetryRecord& last = r.records[kBurstFrom - 1];
  EXPECT_EQ(static_cast<SupervisorState>(last.state), SupervisorState::kTracking);
  EXPECT_GT(last.current_a.cwiseAbs().maxCoeff(), 0.0);  // holding against the flow
}

/// Tracking with current flowing in that cycle: zeroing the current after it is then a change to see.
bool energized_tracking(const hal::TelemetryRecord& rec) {
  return static_cast<SupervisorState>(rec.state) == SupervisorState::kTracking &&
         rec.current_a.cwiseAbs().maxCoeff() > 0.0;
}

TEST(Overrun, BurstOfConsecutiveOverrunsLatchesAndZeroesCurrentTheNextCycle) {
  const firmware::Scenario cfg = scenario_at_200_hz();
  const auto burst = static_cast<std::uint64_t>(cfg.supervisor.overrun_fault_count);  // 3 by default
  // The fault must come at the end of the first cycle that completes overrun_fault_count overruns in a
  // row by the runner's own count: the burst's last cycle when only the burst overran, earlier when the
  // host made cycles before it overrun too, never later (the burst guarantees the run). Hosts do: under
  // qemu-user the first cycles of a fresh process run code the emulator translates on first use: cycles
  // 0, 2, 3 or 4 overran the 5 ms period in most runs on a loaded 2-core host, two of them in a row in
  // about half, and a third in a row latches the fault before the burst. When that happens before the
  // robot is tracking with current on, the loop had nothing to zero: that run proves nothing and is
  // repeated (the code is translated by then), up to kAttempts times.
  constexpr int kAttempts = 5;
  BurstRun r;
  int attempt = 0;
  do {
    r = run_with_burst(cfg, burst);
    ++attempt;
  } while (r.limit_reached_at && *r.limit_reached_at < r.records.size() &&
           !energized_tracking(r.records[*r.limit_reached_at]) && attempt < kAttempts);
  ASSERT_TRUE(r.limit_reached_at.has_value()) << "the burst did not make " << burst << " overruns in a row";
  const std::uint64_t limit_at = *r.limit_reached_at;
  EXPECT_LT(limit_at, kBurstFrom + burst);
  ASSERT_LT(limit_at + 1, r.records.size());
  ASSERT_TRUE(energized_tracking(r.records[limit_at]))
      << "in each of " << kAttempts << " runs the host stalled " << burst << " cycles in a row before tracking";
  ASSERT_TRUE(r.reported_at.has_value());
  EXPECT_EQ(*r.reported_at, limit_at);
  const std::uint64_t next = limit_at + 1;
  for (std::uint64_t i = 0; i < next; ++i) ASSERT_EQ(r.records[i].fault_flags, 0u) << "cycle " << i;
  EXPECT_EQ(r.records[next].fault_flags, firmware::kFaultOverrun);
  for (std::uint64_t i = next; i < r.records.size(); ++i) {
    ASSERT_EQ(static_cast<SupervisorState>(r.records[i].state), SupervisorState::kFault) << "cycle " << i;
    ASSERT_EQ(r.records[i].current_a.cwiseAbs().maxCoeff(), 0.0) << "cycle " << i;
    ASSERT_EQ(r.records[i].u_tpm.norm(), 0.0) << "cycle " << i;
  }
  EXPECT_EQ(r.fault_flags, firmware::kFaultOverrun);
}

TEST(Overrun, OneOverrunFewerThanTheLimitThenANormalCycleIsNoFault) {
  const firmware::Scenario cfg = scenario_at_200_hz();
  ASSERT_GE(cfg.supervisor.overrun_fault_count, 2);
  const auto burst = static_cast<std::uint64_t>(cfg.supervisor.overrun_fault_count - 1);
  // The claim needs the burst to stay one short of the limit. On a shared host a normal cycle next to it
  // is at times delayed past the period as well (the runner counts it; that run then rightly faults and
  // says nothing about this claim), so such a run is repeated, up to kAttempts times.
  constexpr int kAttempts = 5;
  BurstRun r;
  int attempt = 0;
  do {
    r = run_with_burst(cfg, burst);
    ++attempt;
  } while (r.longest_overrun_run >= cfg.supervisor.overrun_fault_count && attempt < kAttempts);
  ASSERT_LT(r.longest_overrun_run, cfg.supervisor.overrun_fault_count)
      << "in each of " << kAttempts << " runs the host delayed a cycle next to the burst past the period";
  expect_tracking_before_burst(r);
  EXPECT_GE(r.overruns, burst);  // not vacuous: the burst did overrun
  EXPECT_FALSE(r.reported_at.has_value());
  ASSERT_EQ(r.records.size(), kCycles);
  for (std::uint64_t i = 0; i < r.records.size(); ++i) {
    ASSERT_EQ(r.records[i].fault_flags, 0u) << "cycle " << i;
    ASSERT_NE(static_cast<SupervisorState>(r.records[i].state), SupervisorState::kFault) << "cycle " << i;
  }
  EXPECT_EQ(static_cast<SupervisorState>(r.records.back().state), SupervisorState::kTracking);
  EXPECT_EQ(r.fault_flags, 0u);
}

}  // namespace
}  // namespace ema::testing
