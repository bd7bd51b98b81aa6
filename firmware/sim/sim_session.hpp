// Wiring of the loop to the simulated HAL, run in virtual time as fast as the CPU allows.
#pragma once

#include "firmware/controller_loop.hpp"
#include "firmware/log_row.hpp"
#include "firmware/run_summary.hpp"
#include "firmware/sim/scenario.hpp"
#include "hal/event_sink.hpp"
#include "sim_hal/sim_coil_drivers.hpp"
#include "sim_hal/sim_plant.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>

namespace ema::firmware {

/// Sees every cycle of a simulated run: what the loop recorded, with the plant's truth.
using SimCycleObserver = std::function<void(const LogRow&)>;

/// Optional: puts a transport between the simulated tracker and the loop (tests of a position source on
/// real sockets). Given the tracker, returns the source the loop polls instead.
using PositionRelay = std::function<std::unique_ptr<hal::PositionSource>(hal::PositionSource& tracker)>;

/// The simulated plant that cfg's [plant], [coils] and [sim] describe (the bench's true actuation matrix is
/// the calibrated one times 1 + sim.actuation_error). Shared with ema-bench-sim, which sets the coil
/// model off because its driver nodes carry the coils' L/R.
sim::SimPlantConfig plant_config(const Scenario& cfg);

/// The simulated bench (plant, tracker, joystick script, coil drivers, estimator with its injected faults)
/// and the loop wired to it. Each step() advances the bench by one loop period of virtual time and runs one
/// cycle of the loop there, so whoever calls step() sets the pace: run_simulation() as fast as the CPU
/// allows, or a fixed-rate runner in real time.
class SimSession {
 public:
  /// Builds everything cfg names; on_cycle (copied) sees every cycle. Start-up only: allocates.
  explicit SimSession(const Scenario& cfg, SimCycleObserver on_cycle = {}, const PositionRelay& relay = {});
  ~SimSession();
  SimSession(const SimSession&) = delete;
  SimSession& operator=(const SimSession&) = delete;

  /// The tracker images the robot up to the next cycle instant (one period after the previous one, the
  /// first at t = 0), the plant is integrated to it, and the loop runs its cycle. On the real-time thread
  /// when a runner drives the session: never blocks or allocates.
  void step();

  /// Ends the run early (SIGINT/SIGTERM): one shutdown cycle commands the safe state, and the summary's
  /// verdict is interrupted.
  void interrupt();

  /// The loop, for what a runner's wiring forwards to it (overrun reports, shutdown requests).
  ControllerLoop& loop();
  /// The summary of the cycles run so far.
  RunSummary summary() const;
  /// The simulated coil drivers, for what reached the coils (a check of the loop apart from its record).
  const sim::SimCoilDrivers& drivers() const;

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

/// Runs the configured scenario for sim.duration_s and returns its summary; on_cycle sees every cycle. When
/// stop is given and becomes true, the run ends at the next cycle boundary (SimSession::interrupt()). events,
/// when given, receives the loop's events (docs/event-log.md).
RunSummary run_simulation(const Scenario& cfg, const SimCycleObserver& on_cycle = {},
                          const std::atomic<bool>* stop = nullptr, const PositionRelay& relay = {},
                          hal::EventSink* events = nullptr);

}  // namespace ema::firmware
