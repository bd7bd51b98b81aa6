# libFuzzer targets (clang only): one per frame decoder, plus the supervisor, error frames and the
# candump parser. Built when EMA_BUILD_FUZZERS is ON; drivers/fuzz/run_fuzzers.sh builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EMA_BUILD_FUZZERS needs clang (-fsanitize=fuzzer); configure with CMAKE_CXX_COMPILER=clang++")
endif()

set(EMA_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)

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
target_compile_options(ema_can_fuzz_code PRIVATE ${EMA_FUZZ_FLAGS})

set(EMA_FUZZ_TARGETS setpoint_group setpoint_fd sync nmt heartbeat status emcy supervisor error_frame candump)
set(index 1)
foreach(name IN LISTS EMA_FUZZ_TARGETS)
  add_executable(fuzz_can_${name} fuzz_decoders.cpp $<TARGET_OBJECTS:ema_can_fuzz_code>)
  target_compile_definitions(fuzz_can_${name} PRIVATE FUZZ_TARGET=${index})
  target_compile_options(fuzz_can_${name} PRIVATE ${EMA_FUZZ_FLAGS})
  target_link_options(fuzz_can_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_can_${name} PRIVATE ema_can_fuzz_code ema_warnings)
  list(APPEND fuzz_target_files fuzz_can_${name})
  math(EXPR index "${index} + 1")
endforeach()
# The position datagram decoder and its MAC (drivers/udp/), seeded from position_corpus/ by run_fuzzers.sh;
# named fuzz_can_* so run_fuzzers.sh picks it up. libsodium itself is not instrumented.
add_executable(fuzz_can_position_datagram fuzz_position_datagram.cpp ../udp/position_datagram.cpp
               ../udp/datagram_key.cpp)
target_include_directories(fuzz_can_position_datagram PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fuzz_can_position_datagram PRIVATE ${EMA_FUZZ_FLAGS})
target_link_options(fuzz_can_position_datagram PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_can_position_datagram PRIVATE PkgConfig::SODIUM ema_warnings)
list(APPEND fuzz_target_files fuzz_can_position_datagram)
add_custom_target(ema_can_fuzzers DEPENDS ${fuzz_target_files})
