# drivers/: Linux implementations of hal/ (SocketCAN, coil-driver protocol, UDP position source, evdev joystick).

# The coil-driver protocol: pure codec, E2E, bus load, link configuration and the receive-side supervision.
# No OS headers: the controller, the driver emulator (sim_hal/), the tools and the fuzzers share it.
add_library(ema_can_protocol STATIC
  can/bus_load.cpp
  can/bus_load_monitor.cpp
  can/candump.cpp
  can/can_link_config.cpp
  can/driver_supervisor.cpp
  can/e2e.cpp
  can/frame_signals.cpp
  can/protocol.cpp
  can/setpoint_packer.cpp
)
target_include_directories(ema_can_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_can_protocol PUBLIC ema_hal Eigen3::Eigen PRIVATE ema_warnings)

# SocketCAN (Linux headers): the raw socket and the hal::CoilOutput / hal::DriverMonitor over it.
add_library(ema_can_socket STATIC
  can/can_coil_bus.cpp
  can/socketcan.cpp
)
target_link_libraries(ema_can_socket PUBLIC ema_can_protocol PRIVATE ema_warnings)

# Prints the worst-case bus-load table quoted in docs/can-protocol.md and the README.
add_executable(ema-busload tools/busload_main.cpp)
target_link_libraries(ema-busload PRIVATE ema_can_protocol ema_warnings)

# The codec on the command line (candump log in, signals out and back), for the DBC cross-check.
add_executable(ema-canframe tools/canframe_main.cpp)
target_link_libraries(ema-canframe PRIVATE ema_can_protocol ema_warnings)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(EMA_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
add_subdirectory(clock_sync)
add_subdirectory(udp)
add_subdirectory(telemetry)
add_subdirectory(igtl)  # the OpenIGTLink parts only where EMA_HAVE_IGTL
add_subdirectory(input)
