# drivers/ unit tests.
ema_add_gtest(drivers_can_protocol_test
  SOURCES test_e2e.cpp test_protocol.cpp test_bus_load.cpp test_can_link_config.cpp
  LIBS ema_can_protocol)

# The DBC file against the codec, read and written by python-can and canmatrix (Debian's python3).
add_test(NAME drivers.dbc_crosscheck
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dbc_crosscheck.py $<TARGET_FILE:ema-canframe>
          ${PROJECT_SOURCE_DIR}/drivers/can/ema_coils.dbc ${CMAKE_CURRENT_BINARY_DIR}/dbc_crosscheck)
add_test(NAME drivers.dbc_up_to_date COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc_current.sh)
