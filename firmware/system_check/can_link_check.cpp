#include "firmware/system_check/can_link_check.hpp"

#include "drivers/can/protocol.hpp"

#include <linux/can/netlink.h>

#include <cmath>
#include <string>

namespace ema::firmware::system_check {
namespace {

using drivers::can::CanLinkConfig;

std::string whole(double v) { return std::to_string(std::llround(v)); }

// The command that sets the link as the configuration needs it (the settings only change while down).
std::string setup_command(const CanLinkConfig& c) {
  const std::string& n = c.interface_name;
  std::string s = "ip link set " + n + " down && ip link set " + n + " type can bitrate " + whole(c.nominal_bitrate_bps);
  if (c.fd) s += " dbitrate " + whole(c.data_bitrate_bps) + " fd on";
  return s + " restart-ms 100 berr-reporting on && ip link set " + n + " up";
}

const char* state_name(std::uint32_t s) {
  switch (s) {
    case CAN_STATE_ERROR_ACTIVE: return "error-active";
    case CAN_STATE_ERROR_WARNING: return "error-warning";
    case CAN_STATE_ERROR_PASSIVE: return "error-passive";
    case CAN_STATE_BUS_OFF: return "bus-off";
    case CAN_STATE_STOPPED: return "stopped";
    case CAN_STATE_SLEEPING: return "sleeping";
    default: return "unknown";
  }
}

CheckLine line(const char* name, std::string expected) {
  CheckLine l;
  l.name = name;
  l.expected = std::move(expected);
  return l;
}

// A bus-level line of a virtual bus: nothing to verify there.
CheckLine virtual_bus(const char* name, std::string expected, const CanLinkFacts& f) {
  CheckLine l = line(name, std::move(expected));
  l.outcome = Outcome::kWarn;
  l.found = f.kind.empty() ? "no bit timing, virtual bus" : f.kind + ": no bit timing, virtual bus";
  l.fix = "on the board, can.interface = the CAN controller's interface (can0)";
  return l;
}

CheckLine interface_line(const CanLinkFacts& f, const CanLinkConfig& c) {
  CheckLine l = line("can interface", c.interface_name + " present, up, a CAN controller (can.interface)");
  const std::string kind = f.kind.empty() ? "no kind" : "kind " + f.kind;
  l.outcome = Outcome::kFail;
  if (!f.error.empty()) {
    l.found = f.name + ": " + f.error;
    l.fix = "run the check where rtnetlink can be read (the board itself)";
  } else if (!f.exists) {
    l.found = "no interface " + f.name;
    l.fix = "load the CAN controller's driver, then " + setup_command(c) + " (a test bench: ip link add dev " +
            f.name + " type vcan && ip link set " + f.name + " up)";
  } else if (!f.can_type) {
    l.found = f.name + " (" + kind + ") is not a CAN interface";
    l.fix = "can.interface = the CAN controller's interface (ip -details link show type can)";
  } else if (!f.up) {
    l.found = f.name + " (" + kind + ") is down";
    l.fix = "ip link set " + f.name + " up";
  } else if (!f.has_can_info) {
    l.outcome = Outcome::kWarn;
    l.found = f.name + " (" + kind + ") is up: a virtual bus, no transceiver, only an emulated bench answers";
    l.fix = "on the board, can.interface = the CAN controller's interface (can0)";
  } else {
    l.outcome = Outcome::kPass;
    l.found = f.name + " (" + kind + ") is up";
  }
  return l;
}

CheckLine state_line(const CanLinkFacts& f, const CanLinkConfig& c) {
  CheckLine l = line("can state", "error-active");
  if (!f.has_can_info) return virtual_bus("can state", l.expected, f);
  l.found = state_name(f.state);
  if (f.berr_known)
    l.found += " (transmit errors " + std::to_string(f.tx_errors) + ", receive errors " + std::to_string(f.rx_errors) + ")";
  if (f.state == CAN_STATE_ERROR_ACTIVE) return l;
  if (f.state == CAN_STATE_ERROR_WARNING || f.state == CAN_STATE_ERROR_PASSIVE) {
    l.outcome = Outcome::kWarn;
    l.found += ": frames are failing on the bus";
    l.fix = "check termination (120 ohm at both ends), wiring and every node's bit rate; ip -details -statistics "
            "link show " + c.interface_name;
    return l;
  }
  l.outcome = Outcome::kFail;
  l.fix = f.state == CAN_STATE_BUS_OFF ? "fix the bus (termination, wiring, bit rates), then ip link set " +
                                             c.interface_name + " down && ip link set " + c.interface_name + " up"
                                       : "ip link set " + c.interface_name + " up";
  return l;
}

bool near(std::uint32_t actual, double wanted) {
  return std::abs(static_cast<double>(actual) - wanted) <= kBitrateTolerance * wanted;
}

CheckLine bitrate_line(const CanLinkFacts& f, const CanLinkConfig& c) {
  const std::string expected = whole(c.nominal_bitrate_bps) + " bit/s within 0.5 % (can.bitrate_bps)";
  if (!f.has_can_info) return virtual_bus("can bit rate", expected, f);
  CheckLine l = line("can bit rate", expected);
  l.found = f.bitrate_bps == 0 ? "no bit rate set" : std::to_string(f.bitrate_bps) + " bit/s";
  if (!near(f.bitrate_bps, c.nominal_bitrate_bps)) {
    l.outcome = Outcome::kFail;
    l.fix = setup_command(c);
  }
  return l;
}

CheckLine data_bitrate_line(const CanLinkFacts& f, const CanLinkConfig& c) {
  const std::string expected = "CAN FD on, data phase " + whole(c.data_bitrate_bps) +
                               " bit/s within 0.5 % (can.fd = true, can.data_bitrate_bps)";
  if (!f.has_can_info) return virtual_bus("can fd data rate", expected, f);
  CheckLine l = line("can fd data rate", expected);
  const bool fd_on = (f.ctrlmode & CAN_CTRLMODE_FD) != 0;
  l.found = std::string(fd_on ? "CAN FD on" : "CAN FD off") + ", data phase " +
            (f.data_bitrate_bps == 0 ? std::string("not set") : std::to_string(f.data_bitrate_bps) + " bit/s");
  if (!fd_on || !near(f.data_bitrate_bps, c.data_bitrate_bps)) {
    l.outcome = Outcome::kFail;
    l.fix = setup_command(c);
  }
  return l;
}

CheckLine restart_line(const CanLinkFacts& f, const CanLinkConfig& c) {
  const std::string expected = "restart-ms > 0 (bus-off recovers by itself)";
  if (!f.has_can_info) return virtual_bus("can restart-ms", expected, f);
  CheckLine l = line("can restart-ms", expected);
  l.found = "restart-ms " + std::to_string(f.restart_ms);
  if (f.restart_ms == 0) {
    l.outcome = Outcome::kWarn;
    l.found += ": after a bus-off the interface stays off until set down and up by hand";
    l.fix = setup_command(c);
  }
  return l;
}

CheckLine txqueue_line(const CanLinkFacts& f, const CanLinkConfig& c) {
  const TxBurst b = tx_burst(c);
  CheckLine l = line("can txqueuelen", "at least " + std::to_string(b.required()) + " frames: " +
                                           std::to_string(b.per_cycle) + " per cycle x " +
                                           std::to_string(b.watchdog_cycles) + " cycles (can.watchdog_cycles) + " +
                                           std::to_string(b.extra) + " (heartbeat, an NMT start per node)");
  l.found = "txqueuelen " + std::to_string(f.txqueuelen);
  if (!f.has_can_info) {
    // vcan hands each frame to its receivers within the write itself: its queue never fills.
    l.found += " (" + (f.kind.empty() ? std::string("virtual bus") : f.kind) + ": frames are delivered within the write)";
    return l;
  }
  if (f.txqueuelen >= static_cast<std::uint32_t>(b.required())) return l;
  l.fix = "ip link set " + c.interface_name + " txqueuelen " + std::to_string(b.required());
  if (f.txqueuelen < static_cast<std::uint32_t>(b.worst_cycle())) {
    l.outcome = Outcome::kFail;
    l.found += ": one cycle's " + std::to_string(b.worst_cycle()) + " frames at worst do not fit, writes return ENOBUFS";
  } else {
    l.outcome = Outcome::kWarn;
    l.found += ": a bus held up for fewer cycles than the drivers' watchdog fills it (ENOBUFS)";
  }
  return l;
}

CheckLine berr_line(const CanLinkFacts& f, const CanLinkConfig& c) {
  const std::string expected = "berr-reporting on (bus errors reach the controller before a bus-off)";
  if (!f.has_can_info) return virtual_bus("can error reporting", expected, f);
  CheckLine l = line("can error reporting", expected);
  const bool on = (f.ctrlmode & CAN_CTRLMODE_BERR_REPORTING) != 0;
  l.found = on ? "berr-reporting on" : "berr-reporting off";
  if (!on) {
    l.outcome = Outcome::kWarn;
    l.fix = setup_command(c);
  }
  return l;
}

}  // namespace

TxBurst tx_burst(const CanLinkConfig& c) {
  const int coils = static_cast<int>(c.coils.size());
  const int setpoint_frames = c.fd ? 1 : (coils + drivers::can::kCoilsPerGroup - 1) / drivers::can::kCoilsPerGroup;
  TxBurst b;
  b.per_cycle = setpoint_frames + 1;
  b.extra = 1 + static_cast<int>(c.node_ids.size());
  b.watchdog_cycles = c.watchdog_cycles;
  return b;
}

std::vector<CheckLine> check_can_link(const CanLinkFacts& f, const CanLinkConfig& c) {
  std::vector<CheckLine> lines{interface_line(f, c)};
  if (!f.error.empty() || !f.exists || !f.can_type) return lines;
  lines.push_back(state_line(f, c));
  lines.push_back(bitrate_line(f, c));
  if (c.fd) lines.push_back(data_bitrate_line(f, c));
  lines.push_back(restart_line(f, c));
  lines.push_back(txqueue_line(f, c));
  lines.push_back(berr_line(f, c));
  return lines;
}

}  // namespace ema::firmware::system_check
