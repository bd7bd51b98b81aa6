// Helpers shared by the closed-loop tests: load a shipped scenario and collect every cycle of a run.
#pragma once

#include "firmware/sim/scenario.hpp"
#include "firmware/sim/sim_session.hpp"

#include <string>
#include <vector>

namespace ema::testing {

inline firmware::Scenario shipped(const std::string& name, const firmware::ConfigOverrides& o = {}) {
  return firmware::load_scenario(std::string(EMA_CONFIG_DIR) + "/" + name, o);
}

struct SimRun {
  firmware::RunSummary summary;
  std::vector<firmware::LogRow> samples;
};

inline SimRun run(const firmware::Scenario& cfg) {
  SimRun r;
  r.samples.reserve(static_cast<std::size_t>(cfg.sim.duration_s * cfg.rate_hz) + 2);
  r.summary = firmware::run_simulation(cfg, [&r](const firmware::LogRow& s) { r.samples.push_back(s); });
  return r;
}

inline bool running(const firmware::LogRow& s) {
  const auto st = static_cast<firmware::SupervisorState>(s.record.state);
  return st == firmware::SupervisorState::kTracking || st == firmware::SupervisorState::kHold;
}

}  // namespace ema::testing
