# drivers/telemetry/: the telemetry stream from the controller to ema-monitor (docs/telemetry.md).

# The datagram codec: pure, no OS headers (shared with the monitor and the fuzzer). The CRC-32 is the
# position datagram's.
add_library(ema_telemetry_datagram STATIC telemetry_datagram.cpp)
target_include_directories(ema_telemetry_datagram PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_telemetry_datagram PUBLIC ema_udp_datagram PRIVATE ema_warnings)

# The non-blocking UDP socket the controller's logger thread sends through.
add_library(ema_telemetry_sender STATIC telemetry_sender.cpp)
target_link_libraries(ema_telemetry_sender PUBLIC ema_telemetry_datagram PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(drivers_telemetry_test SOURCES tests/test_telemetry_datagram.cpp tests/test_telemetry_sender.cpp
                LIBS ema_telemetry_sender)
endif()
if(EMA_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# A short run of the datagram fuzzer from its seed corpus (clang, its own build directory; the host build
# runs it, a cross build does not register it).
if(EMA_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME telemetry.fuzz_datagram COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh 5)
  set_tests_properties(telemetry.fuzz_datagram PROPERTIES TIMEOUT 1200
                       ENVIRONMENT "EMA_TELEMETRY_FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz-telemetry")
endif()
