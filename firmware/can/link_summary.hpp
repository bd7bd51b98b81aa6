// The CAN HAL's part of the exit summary: the link, the drivers, the position stream, the joystick.
#pragma once

#include "drivers/can/can_coil_bus.hpp"
#include "drivers/udp/udp_position_source.hpp"
#include "firmware/can/operator_joystick.hpp"
#include "firmware/rt/fixed_rate_runner.hpp"
#include "firmware/supervisor.hpp"

#include <cstdint>

namespace ema::firmware::can {

/// Prints, after the run, the loop's epoch on both clocks, its state and faults, the link's counters, every
/// driver node, the UDP position stream's counters (pos null: OpenIGTLink, printed by position_wiring), the joystick's end state and the telemetry written.
void print_link_summary(const drivers::can::CanCoilBus& bus, const hal::DriverReport& r,
                        const drivers::udp::UdpPositionSource* pos, const rt::LoopStats& timing, std::int64_t epoch_ns,
                        std::int64_t epoch_realtime_ns, const EvdevView& view,
                        std::uint64_t telemetry_written, std::uint32_t fault_flags, SupervisorState state);

}  // namespace ema::firmware::can
