# tools/soak/: ema-soak, the soak run on the simulated HAL (docs/soak.md).
add_library(ema_soak STATIC fault_kinds.cpp schedule.cpp cycle_checker.cpp csv_check.cpp soak_run.cpp)
target_include_directories(ema_soak PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_soak PUBLIC ema_firmware_sim PRIVATE ema_system_check ema_warnings)

add_executable(ema-soak main.cpp)
target_link_libraries(ema-soak PRIVATE ema_soak CLI11::CLI11 ema_warnings)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
