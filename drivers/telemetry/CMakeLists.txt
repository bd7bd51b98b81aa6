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
                tests/test_fuzz_corpus.cpp LIBS ema_telemetry_sender)
  # The fuzzer's committed seeds (drivers/telemetry/fuzz/gen_corpus.py) decode as valid (test_fuzz_corpus.cpp).
  target_compile_definitions(drivers_telemetry_test PRIVATE
                             EMA_TELEMETRY_CORPUS_DIR="${PROJECT_SOURCE_DIR}/drivers/telemetry/fuzz/corpus")
endif()
if(EMA_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
