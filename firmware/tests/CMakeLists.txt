# firmware/ unit tests.
ema_add_gtest(ema_firmware_tests SOURCES test_supervisor.cpp test_law_config.cpp LIBS ema_firmware)
target_compile_definitions(ema_firmware_tests PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
