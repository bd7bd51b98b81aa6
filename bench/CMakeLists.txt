# bench/: the emulated bench on a real CAN interface (ema-bench-sim): coil driver nodes, the field stage,
# the plant and the tracker, with injectable faults. A test instrument, never board code: it composes the
# simulation (sim_hal/, firmware/sim/) with the wire side (drivers/).
add_library(ema_bench STATIC bus_arbiter.cpp driver_node.cpp fault_schedule.cpp frame_faults.cpp tracker_faults.cpp)
target_link_libraries(ema_bench PUBLIC ema_can_protocol ema_udp_datagram ema_sim_hal PRIVATE ema_warnings)

add_library(ema_bench_sim STATIC bench_config.cpp bench_truth.cpp emulated_bench.cpp options.cpp)
target_link_libraries(ema_bench_sim PUBLIC ema_bench ema_firmware_sim ema_can_socket ema_udp ema_rt
                      PRIVATE ema_warnings)

if(EMA_HAVE_IGTL)
  target_link_libraries(ema_bench_sim PUBLIC ema_igtl)
endif()

add_executable(ema-bench-sim main.cpp)
target_link_libraries(ema-bench-sim PRIVATE ema_bench_sim ema_warnings)
install(TARGETS ema-bench-sim RUNTIME DESTINATION bin COMPONENT bench)

if(EMA_BUILD_TESTS)
  ema_add_gtest(bench_test SOURCES tests/test_bus_arbiter.cpp tests/test_driver_node.cpp tests/test_frame_faults.cpp
                tests/test_tracker_faults.cpp tests/test_tracker_clock.cpp tests/test_fault_schedule.cpp tests/test_bench_config.cpp tests/test_bench_truth.cpp LIBS ema_bench_sim)
  target_compile_definitions(bench_test PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  # The executable's option parsing: runs no bus (the options are refused before anything is opened).
  # In a cross build the bench runs under the emulator (CMAKE_CROSSCOMPILING_EMULATOR, empty on the host).
  add_test(NAME bench.bad_options
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/bench_options_test.sh $<TARGET_FILE:ema-bench-sim>
                   ${PROJECT_SOURCE_DIR}/config/hil_feasible_eq29_1d.toml ${CMAKE_CROSSCOMPILING_EMULATOR})
endif()
