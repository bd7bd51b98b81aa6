// Worst-case bus load of a coil-link configuration.
//
// Frame lengths follow Linux include/linux/can/length.h: the dynamically stuffed part of a frame (classic:
// header + data + CRC field with delimiter; FD: header + data) of L bits grows to L + (L - 1) / 4 in the
// worst case (one stuff bit every four bits after the first), the FD CRC field (with its fixed stuff
// bits), the footer (ACK slot, ACK delimiter, EOF = 9) and the intermission (3) are not stuffed.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace ema::drivers::can {

inline constexpr double kMaxBusLoad = 0.70;  ///< configurations above this worst-case load are refused

/// [bits] of one classic frame with a standard (or extended) identifier, with or without worst-case
/// stuffing. data_len 0..8.
constexpr int classic_frame_bits(int data_len, bool extended_id, bool worst_case) {
  const int stuffed = (extended_id ? 39 : 19) + 8 * data_len + 16;  // header + data + CRC15 + delimiter
  return (worst_case ? stuffed + (stuffed - 1) / 4 : stuffed) + 9 + 3;
}

/// Bits of a CAN FD frame split into the phases at the nominal and at the data bit rate.
struct FdFrameBits {
  int nominal_phase = 0;  ///< [bits] SOF..BRS (with their stuff bits), ACK, EOF, intermission
  int data_phase = 0;     ///< [bits] ESI, DLC, data, stuff count, CRC, fixed stuff bits, CRC delimiter
  constexpr int total() const { return nominal_phase + data_phase; }
};

/// [bits] of one CAN FD frame with bit-rate switch. data_len must be a CAN FD length (0..8, 12, 16, 20,
/// 24, 32, 48, 64).
constexpr FdFrameBits fd_frame_bits(int data_len, bool extended_id, bool worst_case) {
  const int header = extended_id ? 41 : 22;
  const int arbitration = header - 5;  // up to and including BRS; ESI and DLC are sent at the data rate
  const int stuffed = header + 8 * data_len;
  const int stuffed_total = worst_case ? stuffed + (stuffed - 1) / 4 : stuffed;
  const int arbitration_total = worst_case ? arbitration + (arbitration - 1) / 4 : arbitration;
  const int crc_field = data_len <= 16 ? 28 : 33;
  return FdFrameBits{arbitration_total + 9 + 3, stuffed_total - arbitration_total + crc_field};
}

/// The traffic a configuration produces.
struct BusLoadInput {
  int coil_count = 8;
  int node_count = 8;
  double loop_rate_hz = 1000.0;              ///< [Hz] setpoint frames + SYNC per second
  double heartbeat_period_s = 0.1;           ///< [s] each driver node's heartbeat
  double controller_heartbeat_period_s = 0.1;  ///< [s] the controller's heartbeat
  double status_period_s = 0.02;             ///< [s] each coil channel's status frame
  bool fd = false;                           ///< setpoints in one CAN FD frame
  double nominal_bitrate_bps = 1e6;          ///< [bit/s]
  double data_bitrate_bps = 5e6;             ///< [bit/s] CAN FD data phase
};

/// One class of frames in the load budget.
struct BusLoadLine {
  const char* name = "";
  double frames_per_s = 0.0;   ///< [1/s]
  double frame_time_s = 0.0;   ///< [s] worst-case duration of one frame on the bus
  double load = 0.0;           ///< [fraction of bus time]
};

struct BusLoad {
  std::array<BusLoadLine, 5> lines{};  ///< setpoints, SYNC, status, driver heartbeats, controller hb
  double total = 0.0;                  ///< [fraction of bus time] worst case
};

/// Worst-case load of the periodic traffic (NMT and emergencies are event-driven and not included).
/// Inputs must be positive; see CanLinkConfig::validate().
BusLoad compute_bus_load(const BusLoadInput& in);

/// Message naming the numbers when the load exceeds limit, nullopt otherwise. Start-up only (allocates).
std::optional<std::string> check_bus_load(const BusLoadInput& in, double limit = kMaxBusLoad);

/// Printable table of a load (start-up and tools only).
std::string format_bus_load(const BusLoadInput& in, const BusLoad& load);

}  // namespace ema::drivers::can
