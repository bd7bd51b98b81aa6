# drivers/ unit tests.
ema_add_gtest(drivers_can_unit_test
  SOURCES test_e2e.cpp test_protocol.cpp test_bus_load.cpp test_bus_load_monitor.cpp test_can_link_config.cpp
          test_setpoint_packer.cpp test_driver_supervisor.cpp test_error_frame.cpp test_fuzz_corpus.cpp
  LIBS ema_can_socket)
# The CAN fuzzers' committed seeds (drivers/fuzz/make_can_corpus.py) decode as valid (test_fuzz_corpus.cpp).
target_compile_definitions(drivers_can_unit_test PRIVATE EMA_CAN_CORPUS_DIR="${PROJECT_SOURCE_DIR}/drivers/fuzz/corpus")

ema_add_gtest(drivers_can_no_allocation_test SOURCES test_no_allocation.cpp LIBS ema_can_protocol)

# The rest runs python-can and canmatrix, or a real vcan0: not under qemu-user, so not in a cross build
# (README.md, Cross builds); the host build runs it.
if(CMAKE_CROSSCOMPILING)
  return()
endif()

# The DBC file against the codec, read and written by python-can and canmatrix (Debian's python3).
add_test(NAME drivers.dbc_crosscheck
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dbc_crosscheck.py $<TARGET_FILE:ema-canframe>
          ${PROJECT_SOURCE_DIR}/drivers/can/ema_coils.dbc ${CMAKE_CURRENT_BINARY_DIR}/dbc_crosscheck $<TARGET_FILE:emactl>)
add_test(NAME drivers.dbc_up_to_date COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc_current.sh)
add_test(NAME drivers.dbc_for_nodes COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dbc_for_nodes_test.py
                                        $<TARGET_FILE:ema-controller>)

# The socket and CanCoilBus on a real vcan0, through scripts/vcan-run (native vcan or User-Mode Linux).
add_executable(drivers_socketcan_vcan_test test_socketcan_vcan.cpp)
target_link_libraries(drivers_socketcan_vcan_test PRIVATE ema_can_socket GTest::gtest GTest::gtest_main ema_warnings)
add_test(NAME drivers.socketcan_vcan
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/vcan-run --interfaces vcan0 -- $<TARGET_FILE:drivers_socketcan_vcan_test>)
set_tests_properties(drivers.socketcan_vcan PROPERTIES TIMEOUT 300)
