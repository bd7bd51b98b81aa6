# firmware/telemetry/: the live telemetry stream (docs/telemetry.md), published from the logger thread.
add_library(ema_firmware_telemetry STATIC telemetry_publisher.cpp)
target_link_libraries(ema_firmware_telemetry PUBLIC ema_firmware ema_telemetry_sender ema_rt PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(firmware_telemetry_test SOURCES tests/test_telemetry_stream.cpp LIBS ema_firmware_telemetry)
endif()
