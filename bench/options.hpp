// ema-bench-sim's command line: the scenario, where the bench runs, and the faults it injects.
#pragma once

#include "bench/fault_schedule.hpp"
#include "bench/frame_faults.hpp"
#include "bench/tracker_clock.hpp"

#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

namespace ema::bench {

constexpr double kNever = std::numeric_limits<double>::infinity();  ///< [s] a fault time never reached

/// What the command line asks of the bench: where it runs, what it logs, which faults it injects.
struct Options {
  std::string scenario;
  std::optional<std::string> interface_name, truth;
  std::optional<std::string> bench_truth;  ///< --bench-truth FILE: how the bench differs (bench/bench_truth.hpp)
  std::string udp_host = "127.0.0.1";
  int udp_port = -1;
  /// --position-key-file FILE: sign every datagram (version 2) with the key in FILE, the controller's
  /// [can] position_key_file (same checks: 32 bytes, mode 0600 or 0400).
  std::optional<std::string> position_key_file;
  std::optional<double> duration_s;
  FrameFaultConfig rx, tx;
  double delay_ms = 2.0;
  std::uint64_t seed = 1;
  int hb_stop_node = -1;
  double hb_stop_at_s = kNever;
  int overtemp_node = -1;
  double overtemp_at_s = kNever;
  int preop_node = -1;
  double preop_at_s = kNever;
  double bus_off_at_s = kNever, bus_off_for_s = 0.0;
  double burst_at_s = kNever, burst_for_s = 0.0;
  std::optional<double> freeze_at_s, stop_at_s;
  double offset_at_s = kNever, offset_m = 0.0;
  double nan_at_s = kNever;
  /// --tracker-clock OFFSET_S:DRIFT_PPM[:STEP_AT_S:STEP_S]: the datagrams' stamps on another computer's
  /// clock (bench/tracker_clock.hpp); default the bench's CLOCK_MONOTONIC.
  TrackerClock tracker_clock;
  /// --igtl: publish the tracker as OpenIGTLink TRANSFORM instead of datagrams: "server:PORT" (the
  /// controller connects, [igtl] role = "client") or "client:HOST:PORT" (it connects to the controller).
  std::optional<std::string> igtl;
  double igtl_restart_at_s = kNever, igtl_restart_for_s = 0.0;  ///< --igtl-restart T:D
  bool quiet = false;
  bool arbitration = false;  ///< --arbitration: the nodes receive at the bus's bit rates (bus_arbiter.hpp)
  double babble_at_s = kNever, babble_for_s = 0.0;  ///< --babble T:D (implies arbitration)
  FaultSchedule schedule;  ///< --schedule FILE (bench/fault_schedule.hpp), on top of the options above
};

/// The usage text (also printed with a usage error).
void print_usage(std::FILE* out);

/// Parses the value of --tracker-clock (OFFSET_S:DRIFT_PPM[:STEP_AT_S:STEP_S]); nullopt and a message naming
/// the field, its value and its range in error when a part is missing, not a number or out of range.
std::optional<TrackerClock> parse_tracker_clock(const std::string& value, std::string& error);

/// Parses the command line. A bad option prints what was wrong and the usage to stderr and exits with 2;
/// --help prints the usage and exits with 0.
Options parse_options(int argc, char** argv);

}  // namespace ema::bench
