// The position source of a CAN-HAL run, by [can] position_source: the UDP datagram (drivers/udp/) or
// OpenIGTLink ([igtl], drivers/igtl/), each with its clock rule, and its lines of the exit summary.
#pragma once

#ifdef EMA_HAVE_IGTL
#include "drivers/igtl/igtl_position_source.hpp"
#endif
#include "drivers/udp/udp_position_source.hpp"
#include "firmware/config/config.hpp"

#include <cstdint>
#include <memory>

namespace ema::firmware::can {

/// One of the two sources, open. Start-up only.
struct PositionWiring {
  std::unique_ptr<drivers::udp::UdpPositionSource> udp;
#ifdef EMA_HAVE_IGTL
  std::unique_ptr<drivers::igtl::IgtlPositionSource> igtl;
  hal::PositionSource& source() { return udp ? static_cast<hal::PositionSource&>(*udp) : *igtl; }
#else
  hal::PositionSource& source() { return *udp; }
#endif
  /// Prints the OpenIGTLink source's lines of the exit summary, when it is the one (the UDP source's are
  /// in print_link_summary).
  void print_summary() const;
};

/// Opens cfg's source with the loop's epoch (CLOCK_MONOTONIC at loop time 0); throws std::runtime_error
/// naming the address, the port and the step that failed.
PositionWiring open_position_source(const ControllerConfig& cfg, std::int64_t epoch_ns);

#ifdef EMA_HAVE_IGTL
/// The OpenIGTLink source's options from [igtl].
drivers::igtl::IgtlSourceOptions igtl_options(const ControllerConfig& cfg, std::int64_t epoch_ns);
#endif

}  // namespace ema::firmware::can
