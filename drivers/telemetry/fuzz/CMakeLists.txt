# libFuzzer target for the telemetry datagram (clang only; EMA_BUILD_FUZZERS=ON). drivers/telemetry/fuzz/run.sh
# builds it and runs it from the committed seed corpus.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EMA_BUILD_FUZZERS needs clang (-fsanitize=fuzzer); configure with CMAKE_CXX_COMPILER=clang++")
endif()

set(EMA_TELEMETRY_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)
add_executable(fuzz_telemetry_datagram fuzz_telemetry_datagram.cpp ../telemetry_datagram.cpp
               ../../udp/position_datagram.cpp ../../udp/datagram_key.cpp ../../../tools/monitor/datagram_json.cpp
               ../../../firmware/supervisor.cpp)
target_include_directories(fuzz_telemetry_datagram PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fuzz_telemetry_datagram PRIVATE ${EMA_TELEMETRY_FUZZ_FLAGS})
target_link_options(fuzz_telemetry_datagram PRIVATE -fsanitize=fuzzer,address,undefined)
# firmware/supervisor.cpp: describe_faults, the fault names in the JSON (it depends on nothing else);
# udp/datagram_key.cpp: the position codec's MAC (libsodium, not instrumented).
target_link_libraries(fuzz_telemetry_datagram PRIVATE PkgConfig::SODIUM ema_warnings)
