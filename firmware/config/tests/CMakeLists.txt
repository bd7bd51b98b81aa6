# firmware/config/ tests: sections read from files (the shipped scenarios and small files that include them).
ema_add_gtest(firmware_config_test SOURCES test_can_config.cpp test_igtl_config.cpp test_law_config.cpp
              test_reachable_gradient_config.cpp LIBS ema_firmware_sim)
target_compile_definitions(firmware_config_test PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
