# drivers/udp/: the position datagram from the tracking computer, receiver and sender.

# The datagram codec and its MAC (libsodium): no OS headers (shared with the fuzzer).
add_library(ema_udp_datagram STATIC position_datagram.cpp datagram_key.cpp)
target_include_directories(ema_udp_datagram PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_udp_datagram PUBLIC PkgConfig::SODIUM PRIVATE ema_warnings)

# The UDP sockets: hal::PositionSource on the controller's side, the sender on the tracker's; the key file.
add_library(ema_udp STATIC udp_position_source.cpp udp_position_sender.cpp position_key_file.cpp)
target_link_libraries(ema_udp PUBLIC ema_udp_datagram ema_clock_sync ema_hal Eigen3::Eigen PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(drivers_udp_test SOURCES tests/test_position_datagram.cpp tests/test_udp_loopback.cpp
                tests/test_datagram_mac.cpp tests/test_udp_auth.cpp tests/test_position_key_file.cpp LIBS ema_udp)
  # The fuzzer's committed seeds, written by an independent encoder (drivers/fuzz/make_position_corpus.py).
  target_compile_definitions(drivers_udp_test PRIVATE
                             EMA_POSITION_CORPUS_DIR="${PROJECT_SOURCE_DIR}/drivers/fuzz/corpus/position_datagram")
  # Its own executable: the counting operator new replaces the global one for the whole program.
  ema_add_gtest(drivers_udp_no_allocation_test SOURCES tests/test_udp_no_allocation.cpp LIBS ema_udp)
endif()
if(EMA_BUILD_BENCHMARKS)
  # Google Benchmark of the per-datagram checks (run: build/release/drivers/udp/ema_benchmark_datagram).
  add_executable(ema_benchmark_datagram benchmarks/datagram_verify_benchmark.cpp)
  target_link_libraries(ema_benchmark_datagram PRIVATE ema_udp_datagram benchmark::benchmark benchmark::benchmark_main
                        ema_warnings)
endif()
