# drivers/udp/: the position datagram from the tracking computer, receiver and sender.

# The datagram codec: pure, no OS headers (shared with the fuzzer).
add_library(ema_udp_datagram STATIC position_datagram.cpp)
target_include_directories(ema_udp_datagram PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_udp_datagram PRIVATE ema_warnings)

# The UDP sockets: hal::PositionSource on the controller's side, the sender on the tracker's.
add_library(ema_udp STATIC udp_position_source.cpp udp_position_sender.cpp)
target_link_libraries(ema_udp PUBLIC ema_udp_datagram ema_clock_sync ema_hal Eigen3::Eigen PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  ema_add_gtest(drivers_udp_test SOURCES tests/test_position_datagram.cpp tests/test_udp_loopback.cpp
                LIBS ema_udp)
  # Its own executable: the counting operator new replaces the global one for the whole program.
  ema_add_gtest(drivers_udp_no_allocation_test SOURCES tests/test_udp_no_allocation.cpp LIBS ema_udp)
endif()
