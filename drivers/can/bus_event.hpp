// Controller and bus state changes, as decoded from SocketCAN error frames.
#pragma once

#include <cstdint>

namespace ema::drivers::can {

struct BusEvent {
  bool bus_off = false;         ///< the controller went bus-off (no traffic until restarted)
  bool error_passive = false;   ///< TX or RX error counter reached 128
  bool error_warning = false;   ///< TX or RX error counter reached 96
  bool back_to_active = false;  ///< the controller is error-active again
  bool restarted = false;       ///< the controller was restarted after bus-off
  bool tx_timeout = false;      ///< a frame could not be sent in time
  std::uint8_t tx_error_count = 0;
  std::uint8_t rx_error_count = 0;
};

}  // namespace ema::drivers::can
