#include "firmware/can/link_setup.hpp"

#include "drivers/can/protocol.hpp"

#include <cmath>

namespace ema::firmware::can {

LinkSetup link_setup(const drivers::can::CanLinkConfig& link) {
  namespace p = drivers::can;
  LinkSetup s;
  s.interface_name = link.interface_name;
  s.bitrate_bps = std::lround(link.nominal_bitrate_bps);
  s.fd = link.fd;
  s.data_bitrate_bps = link.fd ? std::lround(link.data_bitrate_bps) : 0;
  const int coils = static_cast<int>(link.coils.size());
  const int setpoint_frames = link.fd ? 1 : (coils + p::kCoilsPerGroup - 1) / p::kCoilsPerGroup;
  s.frames_per_busiest_cycle = setpoint_frames + 1 /* SYNC */ + 1 /* heartbeat */ +
                               static_cast<int>(link.node_ids.size()) /* NMT */;
  s.txqueuelen = s.frames_per_busiest_cycle * kQueuedCycles;
  return s;
}

std::string format_link_setup(const LinkSetup& s) {
  std::string out;
  out += "interface=" + s.interface_name + "\n";
  out += "bitrate=" + std::to_string(s.bitrate_bps) + "\n";
  out += std::string("fd=") + (s.fd ? "on" : "off") + "\n";
  if (s.fd) out += "dbitrate=" + std::to_string(s.data_bitrate_bps) + "\n";
  out += "restart_ms=" + std::to_string(s.restart_ms) + "\n";
  out += "txqueuelen=" + std::to_string(s.txqueuelen) + "\n";
  return out;
}

}  // namespace ema::firmware::can
