# firmware/ unit tests.
ema_add_gtest(ema_firmware_tests SOURCES test_supervisor.cpp test_law_config.cpp test_fault_detector.cpp LIBS ema_firmware_sim)
target_compile_definitions(ema_firmware_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
