# sim_hal/bench/: the emulated bench on a real CAN interface: driver nodes, field stage, plant, tracker.
# The pure parts (no socket) live here; the executable ema-bench-sim is in firmware/can/.
add_library(ema_bench STATIC driver_node.cpp frame_faults.cpp tracker_faults.cpp)
target_link_libraries(ema_bench PUBLIC ema_can_protocol ema_udp_datagram ema_sim_hal PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(sim_bench_test SOURCES tests/test_driver_node.cpp tests/test_frame_faults.cpp
                tests/test_tracker_faults.cpp LIBS ema_bench)
  # The executable's option parsing: runs no bus (the options are refused before anything is opened).
  add_test(NAME sim_bench.bad_options
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/bench_options_test.sh $<TARGET_FILE:ema-bench-sim>
                   ${PROJECT_SOURCE_DIR}/config/hil_feasible_eq29_1d.toml)
endif()
