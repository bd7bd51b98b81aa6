# firmware/can/: the controller wired to the CAN link, and the bench simulator executable.

# [can] parsing (firmware/can_config.cpp) validates the link with the protocol library.
target_link_libraries(ema_firmware PUBLIC ema_can_protocol)

# The controller's wiring to CanCoilBus and the UDP position source; ema-controller dispatches to it for
# hal.kind = "can".
add_library(ema_firmware_can STATIC can_session.cpp)
target_link_libraries(ema_firmware_can PUBLIC ema_firmware ema_can_socket ema_udp ema_rt ema_input PRIVATE ema_warnings)
target_link_libraries(ema-controller PRIVATE ema_firmware_can)

# The emulated bench: driver nodes, field stage, plant and tracker over a real CAN interface.
add_executable(ema-bench-sim bench_main.cpp)
target_link_libraries(ema-bench-sim PRIVATE ema_firmware_can ema_bench ema_warnings)
install(TARGETS ema-bench-sim RUNTIME DESTINATION bin)

if(EMA_BUILD_TESTS)
  ema_add_gtest(firmware_can_config_test SOURCES tests/test_can_config.cpp LIBS ema_firmware)
  target_compile_definitions(firmware_can_config_test PRIVATE EMA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
endif()
