# firmware/ unit tests.
ema_add_gtest(ema_firmware_tests SOURCES test_supervisor.cpp LIBS ema_firmware)
