// What emactl has heard on the bus, decoded with the project's codec: every node (configured or not),
// its heartbeats, each channel's status, its emergencies and E2E failures; the other traffic by kind;
// error frames. scan, monitor and the energizing commands read it. Pure (frames in); allocates.
#pragma once

#include "drivers/can/bus_event.hpp"
#include "drivers/can/protocol.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ema::tools::emactl {

/// The newest status of one channel.
struct ChannelView {
  std::uint8_t channel = 0;
  double current_a = 0.0;           ///< [A]
  int temperature_c = 0;            ///< [degC]
  double supply_v = 0.0;            ///< [V]
  std::uint16_t error_flags = 0;
  std::uint64_t frames = 0;
  std::uint64_t repeated_counter = 0;  ///< same E2E counter as the previous frame of this channel
  std::optional<std::uint8_t> last_counter;
  double first_s = 0.0, last_s = 0.0;  ///< [s] reception times
};

struct NodeView {
  std::uint8_t node_id = 0;
  std::uint64_t heartbeats = 0;
  std::optional<drivers::can::NodeState> state;
  std::uint16_t error_flags = 0;
  std::uint64_t heartbeat_repeated = 0;   ///< heartbeat with the previous heartbeat's counter
  std::uint64_t heartbeat_out_of_order = 0;  ///< counter neither the previous one nor its successor
  std::optional<std::uint8_t> last_hb_counter;
  std::uint64_t status_frames = 0;
  std::uint64_t e2e_wrong_crc = 0;        ///< heartbeat, status or EMCY frames failing their CRC
  std::uint64_t wrong_length = 0;
  std::uint64_t emergencies = 0;
  std::optional<drivers::can::Emcy> last_emcy;
  std::map<std::uint8_t, ChannelView> channels;
  double first_s = 0.0, last_s = 0.0;
};

/// Frames per message kind, for rates and the bus load.
struct TrafficCounters {
  std::uint64_t frames = 0, nmt = 0, sync = 0, setpoints = 0, status = 0, heartbeats = 0, emcy = 0, unknown = 0;
  std::uint64_t controller_heartbeats = 0;  ///< 0x700 + the configured controller node ID
  std::uint64_t error_frames = 0;
  std::uint64_t foreign_frames = 0;         ///< extended or remote frames
  double bus_time_s = 0.0;                  ///< [s] on the wire, worst-case stuffing (docs/can-protocol.md)
  std::optional<drivers::can::Heartbeat> last_controller_heartbeat;
  std::uint64_t controller_e2e_wrong_crc = 0;
  std::vector<double> setpoint_currents_max_a;  ///< [A] largest |current| seen per coil slot (16)
};

class BusView {
 public:
  BusView(std::uint8_t controller_node_id, double current_scale_a_per_count, double nominal_bitrate_bps,
          double data_bitrate_bps);

  /// A frame received at t_s (seconds on any clock the caller keeps).
  void on_frame(const drivers::can::Frame& f, double t_s);
  void on_error_frame(const drivers::can::BusEvent& e);
  void on_foreign_frame() { ++traffic_.foreign_frames; }

  const std::map<std::uint8_t, NodeView>& nodes() const { return nodes_; }
  const TrafficCounters& traffic() const { return traffic_; }
  /// Forgets everything heard so far (the energizing commands read each hold afresh).
  void clear_channels();

 private:
  NodeView& node(std::uint8_t id, double t_s);
  void on_heartbeat(const drivers::can::Frame& f, std::uint8_t id, double t_s);

  std::uint8_t controller_id_;
  double scale_;
  double nominal_bps_, data_bps_;
  std::map<std::uint8_t, NodeView> nodes_;
  TrafficCounters traffic_;
};

/// [s] worst-case time of a frame on the wire (drivers/can/bus_load.hpp's figures).
double worst_case_time_s(const drivers::can::Frame& f, double nominal_bitrate_bps, double data_bitrate_bps);

}  // namespace ema::tools::emactl
