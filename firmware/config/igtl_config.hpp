// The [igtl] section: the OpenIGTLink position source (drivers/igtl/, docs/openigtlink.md), used when
// [can] position_source = "openigtlink".
#pragma once

#include "drivers/igtl/frame_transform.hpp"
#include "firmware/config/config_reader.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ema::firmware {

struct ControllerConfig;

struct IgtlConfig {
  bool present = false;                    ///< an [igtl] section was given
  bool server = true;                      ///< role = "server" (else "client")
  std::string bind = "127.0.0.1";          ///< server: IPv4 address listened on
  std::uint16_t port = 18944;              ///< server: port listened on; client: the server's port
  std::string host = "127.0.0.1";          ///< client: the tracking server
  std::vector<std::string> allowed_peers{"127.0.0.1"};  ///< server: IPv4 addresses accepted
  std::string message = "transform";       ///< transform | position | tdata
  std::string device;                      ///< required device name; empty: any
  std::string element;                     ///< tdata: the tool's element; empty: the first
  drivers::igtl::FrameTransform frame;     ///< units and tracker_to_coil, validated rigid
  std::string clock = "estimated";         ///< same | realtime | estimated
  double reconnect_period_s = 0.5;         ///< [s] client: between connection attempts
  double stream_rate_hz = 100.0;           ///< [Hz] client: asked with STT_*
  double max_message_rate_hz = 500.0;      ///< [Hz] beyond it: flood
};

/// Reads [igtl] into c.igtl (needs [estimator] read first: the stream rate's default). Required when
/// [can] position_source = "openigtlink"; refused otherwise, so a section that would do nothing is said.
void read_igtl(std::optional<Section> s, ControllerConfig& c);

}  // namespace ema::firmware
