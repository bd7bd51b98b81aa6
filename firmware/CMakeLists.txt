# firmware/: what runs on the board: the loop, the supervisor, the configuration, the runtime (rt/), the
# CAN wiring (can/), the pre-flight (system_check/), and ema-controller. The simulated wiring (sim/) is
# the one part that links the simulator; ema-controller composes both. No board library includes
# sim_hal/ or bench/ (cmake/BoardBoundary.cmake checks it on every build).
add_library(ema_firmware STATIC
  config/config.cpp
  config/can_config.cpp
  config/igtl_config.cpp
  config/ipv4_list.cpp
  config/config_reader.cpp
  config/joystick_setup.cpp
  config/law_config.cpp
  config/runtime_config.cpp
  config/settings_text.cpp
  config/supervisor_config.cpp
  config/telemetry_config.cpp
  controller_loop.cpp
  csv_log.cpp
  fault_detector.cpp
  loop_events.cpp
  run_summary.cpp
  supervisor.cpp
  wiring.cpp
)
if(EMA_HAVE_IGTL)
  # Everything above the configuration knows whether the OpenIGTLink source exists in this build.
  target_compile_definitions(ema_firmware PUBLIC EMA_HAVE_IGTL=1)
endif()
target_link_libraries(ema_firmware PUBLIC ema_control ema_hal ema_rt ema_input_decode ema_igtl_frame PkgConfig::TOMLPLUSPLUS
                      PRIVATE ema_warnings)

add_subdirectory(rt)
add_subdirectory(service)
add_subdirectory(telemetry)
add_subdirectory(event_log)
add_subdirectory(can)
add_subdirectory(sim)
add_subdirectory(system_check)

add_executable(ema-controller main.cpp)
target_link_libraries(ema-controller PRIVATE ema_firmware_can ema_firmware_sim ema_system_check ema_event_log CLI11::CLI11
                      ema_warnings)
install(TARGETS ema-controller RUNTIME DESTINATION bin COMPONENT controller)

if(EMA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
  add_subdirectory(config/tests)
endif()
