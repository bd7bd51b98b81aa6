# tools/emactl/: bench commissioning (emactl): scan, monitor, coil-test, wiring-check, calibrate, decode.
# The pure parts (the fit, the step response, the wiring diagnosis, the bus view) are unit-tested; the
# commands over a real vcan in tests/hil/ (emactl_test.sh).
add_library(ema_emactl STATIC
  actuation_fit.cpp
  bus_session.cpp
  bus_view.cpp
  calibrate.cpp
  calibration_io.cpp
  coil_commands.cpp
  coil_probe.cpp
  context.cpp
  decode.cpp
  energizer.cpp
  monitor.cpp
  scan.cpp
  step_response.cpp
  wiring.cpp
)
target_link_libraries(ema_emactl PUBLIC ema_firmware_sim ema_can_socket ema_udp Eigen3::Eigen PRIVATE ema_warnings)

add_executable(emactl main.cpp)
target_link_libraries(emactl PRIVATE ema_emactl CLI11::CLI11 ema_warnings)
install(TARGETS emactl RUNTIME DESTINATION bin COMPONENT controller)  # beside ema-controller

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
