# sim_hal/bench/: the emulated bench on a real CAN interface: driver nodes, field stage, plant, tracker.
# The pure parts (no socket) live here; the executable ema-bench-sim is in firmware/can/.
add_library(ema_bench STATIC driver_node.cpp frame_faults.cpp)
target_link_libraries(ema_bench PUBLIC ema_can_protocol ema_sim_hal PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(sim_bench_test SOURCES tests/test_driver_node.cpp tests/test_frame_faults.cpp LIBS ema_bench)
endif()
