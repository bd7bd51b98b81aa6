# drivers/ unit tests.
ema_add_gtest(drivers_can_protocol_test
  SOURCES test_e2e.cpp test_protocol.cpp test_bus_load.cpp test_can_link_config.cpp
  LIBS ema_can_protocol)
