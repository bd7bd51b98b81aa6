# firmware/: the loop, configuration, wiring of HAL objects, the executables.
add_library(ema_firmware STATIC
  config.cpp
  can_config.cpp
  config_reader.cpp
  controller_loop.cpp
  csv_log.cpp
  joystick_setup.cpp
  law_config.cpp
  run_summary.cpp
  runtime_config.cpp
  sim_session.cpp
  supervisor.cpp
  supervisor_config.cpp
  wiring.cpp
)
target_link_libraries(ema_firmware PUBLIC ema_control ema_hal ema_sim_hal ema_input_decode PkgConfig::TOMLPLUSPLUS
                      PRIVATE ema_warnings)

add_executable(ema-controller main.cpp)
target_link_libraries(ema-controller PRIVATE ema_firmware ema_warnings)
install(TARGETS ema-controller RUNTIME DESTINATION bin)

add_subdirectory(rt)
add_subdirectory(can)
if(EMA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
