// The DBC view of a decoded frame: its message name and its signals' physical values under the names
// drivers/can/ema_coils.dbc gives them, from the project's codec. Tools only (allocates): ema-canframe
// prints it as text for the DBC cross-check, emactl decode as CSV.
#pragma once

#include "drivers/can/frame.hpp"
#include "drivers/can/protocol.hpp"

#include <string>
#include <utility>
#include <vector>

namespace ema::drivers::can {

struct FrameSignals {
  std::string message;  ///< DBC message name (SETPOINT_G1, STATUS_N3, ...), or ID_xxx when not decoded
  std::string error;    ///< empty when decoded; otherwise the decode error (unknown identifier included)
  std::vector<std::pair<std::string, double>> signals;  ///< DBC signal name, physical value
};

/// The signals of a message as the project means them (before encoding), for the cross-check.
void describe(const SetpointGroup& m, FrameSignals& out);
void describe(const SetpointFd& m, FrameSignals& out);
void describe(const Sync& m, FrameSignals& out);
void describe(const Nmt& m, FrameSignals& out);
void describe(const Heartbeat& m, FrameSignals& out);
void describe(const Status& m, FrameSignals& out);
void describe(const Emcy& m, FrameSignals& out);

/// Decodes f at the DBC's current scale (0.01 A/count) and the controller node ID 0x7F.
FrameSignals frame_signals(const Frame& f);

/// Every signal name the DBC defines, in the order emactl decode writes them as CSV columns.
std::vector<std::string> all_signal_names();

}  // namespace ema::drivers::can
