// The only part of emactl that drives current, with the commissioning safety rules:
//   - it runs only when armed (the caller checks --arm) and when no other controller is on the bus: no
//     controller heartbeat and no SYNC for three controller heartbeat periods before it starts, none
//     while it runs;
//   - every coil's setpoint is clamped to the commissioning limit (default 0.5 A, never above the coil's
//     current_limit_a), every change beyond step_a is ramped at ramp_a_per_s, and the time any coil is
//     energized is bounded;
//   - on the end of a command, an error, a failed check, SIGINT or SIGTERM it sends zero setpoints at
//     once (the next cycle) for three cycles, then NMT stop to every configured node.
// It sends setpoints, SYNC and the controller heartbeat from the command's own thread only: when the
// process stops, so do they, and the drivers' setpoint watchdog de-energizes the coils (the backstop).
#pragma once

#include "control/types.hpp"
#include "drivers/can/setpoint_packer.hpp"
#include "firmware/config/config.hpp"
#include "tools/emactl/bus_session.hpp"

#include <functional>
#include <optional>
#include <string>

namespace ema::tools::emactl {

struct EnergizeLimits {
  double limit_a = 0.5;           ///< [A] commissioning limit, reduced per coil to its current_limit_a
  double step_a = 0.1;            ///< [A] largest setpoint change applied in one cycle without ramping
  double ramp_a_per_s = 5.0;      ///< [A/s] rate of larger changes
  double max_energized_s = 60.0;  ///< [s] total time any coil may carry a non-zero setpoint
};

/// Why a hold ended early.
struct HoldOutcome {
  bool ok = true;
  bool safety = false;  ///< a built-in check failed: the energizer has stopped (zero, NMT stop)
  std::string failure;  ///< which check failed, with its figures
};

class Energizer {
 public:
  Energizer(BusSession& bus, const firmware::ControllerConfig& cfg, const EnergizeLimits& limits);
  ~Energizer();  ///< de-energizes (stop()) if the command did not
  Energizer(const Energizer&) = delete;
  Energizer& operator=(const Energizer&) = delete;

  /// [A] effective limit of coil j: min(limit_a, current_limit_a[j]).
  double coil_limit_a(int j) const;

  /// Checks that no other controller is on the bus and that every configured node answers, once (no two
  /// nodes with one ID) and without a fault of its own; resets nodes a lost controller left latched, starts
  /// every configured node and cycles zero setpoints until each reports operational. The error names
  /// what was found (the other controller's frames, a missing node, a node's state and error flags).
  std::optional<std::string> start();

  /// Commands target_a (clamped, ramped) for duration_s of cycles. check runs after every cycle and
  /// returns a failure to end the hold at once: the setpoints are zero from the next cycle on (the
  /// caller may go on with another hold). The built-in checks (a stop signal, the energized-time bound,
  /// another controller, an emergency, a node leaving operational) run first; their failure stops the
  /// energizer (stop()) and every later hold fails at once.
  HoldOutcome hold(const control::CoilVector& target_a, double duration_s,
                   const std::function<std::optional<std::string>()>& check = {});

  /// Zero setpoints for three cycles, then NMT stop to every configured node. Idempotent.
  void stop();

  /// Every frame read while cycling is also given to hook (the commands' sampling).
  void set_frame_hook(std::function<void(const drivers::can::Frame&, double)> hook) { hook_ = std::move(hook); }

  double period_s() const { return period_s_; }
  const EnergizeLimits& limits() const { return limits_; }
  double energized_s() const { return energized_s_; }
  /// [A] largest |setpoint| ever commanded, per coil.
  const control::CoilVector& max_commanded_a() const { return max_commanded_a_; }

 private:
  /// One cycle: ramps the command towards target, sends setpoints + SYNC (+ heartbeat when due), then
  /// reads the bus until the next cycle.
  void cycle(const control::CoilVector& target_a);
  std::optional<std::string> builtin_checks();

  BusSession& bus_;
  std::function<void(const drivers::can::Frame&, double)> hook_;
  const firmware::ControllerConfig& cfg_;
  EnergizeLimits limits_;
  drivers::can::SetpointPacker packer_;
  control::CoilVector command_a_, max_commanded_a_;
  double period_s_;
  double next_cycle_s_ = 0.0, next_heartbeat_s_ = 0.0;
  std::uint8_t hb_counter_ = 0;
  bool started_ = false, stopped_ = false;
  bool sent_ = false;  ///< a frame that may change a node's state was sent
  double energized_s_ = 0.0;
  std::uint64_t sync_seen_ = 0, controller_hb_seen_ = 0, emcy_seen_ = 0;
};

}  // namespace ema::tools::emactl
