# firmware/rt/: the fixed-rate real-time runner, lock-free telemetry, real-time setup.
# Depends on hal/ (TelemetryRecord for the ring sink) and POSIX/Linux only, so firmware/, firmware/can/
# and the tools can all link it without a cycle.
add_library(ema_rt STATIC
  fixed_rate_runner.cpp
  latency_histogram.cpp
  loop_summary.cpp
  rt_setup.cpp
  stop_signal.cpp
)
target_include_directories(ema_rt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_rt PUBLIC ema_hal Threads::Threads PRIVATE ema_warnings)

# Wake-up latency of the runner at a fixed rate, printed next to cyclictest's by scripts/loop-timing.sh.
add_executable(ema-loop-timing loop_timing_main.cpp)
target_link_libraries(ema-loop-timing PRIVATE ema_rt ema_warnings)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
