# libFuzzer targets (clang only; EMA_BUILD_FUZZERS=ON, cmake/Fuzzers.cmake): one per frame decoder, plus
# the supervisor, error frames, the candump parser and the position datagram. scripts/fuzz.sh builds and
# runs them; each has its committed seeds in corpus/<name>/ (make_can_corpus.py, make_position_corpus.py).

# The code under test, instrumented for coverage and sanitizers.
add_library(ema_can_fuzz_code OBJECT
  ../can/candump.cpp
  ../can/can_link_config.cpp
  ../can/bus_load.cpp
  ../can/driver_supervisor.cpp
  ../can/e2e.cpp
  ../can/protocol.cpp
  ../can/socketcan.cpp
)
target_include_directories(ema_can_fuzz_code PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_can_fuzz_code PUBLIC ema_hal PRIVATE ema_warnings)
target_compile_options(ema_can_fuzz_code PRIVATE ${EMA_FUZZ_COMPILE_FLAGS})

# FUZZ_TARGET selects the decoder in fuzz_decoders.cpp (1-based, in this order). An input is a mode byte,
# then frames of 3 header bytes and up to 64 payload bytes: 128 bytes hold one frame of any kind, the
# supervisor's stream gets room for a dozen.
set(EMA_FUZZ_TARGETS setpoint_group setpoint_fd sync nmt heartbeat status emcy supervisor error_frame candump)
set(index 1)
foreach(name IN LISTS EMA_FUZZ_TARGETS)
  set(max_len 128)
  if(name STREQUAL "supervisor")
    set(max_len 512)
  endif()
  ema_add_fuzzer(fuzz_can_${name} SOURCES fuzz_decoders.cpp $<TARGET_OBJECTS:ema_can_fuzz_code>
                 CORPUS corpus/${name} MAX_LEN ${max_len} LIBS ema_hal DEFINITIONS FUZZ_TARGET=${index})
  math(EXPR index "${index} + 1")
endforeach()

# The position datagram decoder and its MAC (drivers/udp/); libsodium itself is not instrumented. A mode
# byte and a version-2 datagram are 89 bytes.
ema_add_fuzzer(fuzz_position_datagram
               SOURCES fuzz_position_datagram.cpp ../udp/position_datagram.cpp ../udp/datagram_key.cpp
               CORPUS corpus/position_datagram MAX_LEN 128 LIBS PkgConfig::SODIUM)
