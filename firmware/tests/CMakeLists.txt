# firmware/ unit tests.
ema_add_gtest(ema_firmware_tests SOURCES test_supervisor.cpp test_fault_detector.cpp LIBS ema_firmware)
