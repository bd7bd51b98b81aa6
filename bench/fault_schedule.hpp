// ema-bench-sim --schedule FILE: many faults, each in its own span of bench time, from a text file (a
// seeded chaos run writes one: tests/hil/chaos_schedule.py). One fault a line, fields separated by blanks,
// '#' to the end of a line a comment:
//
//   T D rx-corrupt               setpoint frames as the nodes receive them: CRC inverted
//   T D tx-corrupt               heartbeat, status and EMCY frames the nodes send: CRC inverted
//   T D heartbeat-stop NODE      node NODE sends no heartbeat
//   T D over-temperature NODE    node NODE over-temperature (EMCY 0x4210 as the span begins)
//   T D pre-operational NODE     node NODE, once operational in the span, drops to pre-operational
//   T D position-nan             every datagram's positions NaN
//   T D position-offset DX       every datagram's position on axis 0 shifted by DX metres
//   T D position-stop            no datagram sent
//
// T: seconds of bench time at which the span begins (0..1e6), D: its length in seconds (> 0, at most 1e6).
#pragma once

#include "bench/driver_node.hpp"
#include "bench/fault_window.hpp"

#include <map>
#include <string>

namespace ema::bench {

struct FaultSchedule {
  FaultWindows rx_corrupt, tx_corrupt;
  FaultWindows position_nan, position_offset, position_stop;
  std::map<int, NodeFaults> nodes;  ///< by node ID
  int faults = 0;                   ///< lines read
};

/// Reads FILE. Throws std::runtime_error naming the file, the line, the field, its value and what is
/// allowed. Every list comes out ordered by the start of its spans.
FaultSchedule load_fault_schedule(const std::string& path);

/// Adds the spans of b to a, keeping every list ordered.
void merge_into(NodeFaults& a, const NodeFaults& b);

}  // namespace ema::bench
