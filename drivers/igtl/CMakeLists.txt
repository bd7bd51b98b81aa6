# drivers/igtl/: the position source on OpenIGTLink (docs/openigtlink.md), through Debian's library
# (libopenigtlink-dev 1.11), and the tracker's side of it (the emulated bench publishes through it).
# The tracker-to-coil transform and its rigidity check: Eigen only (the configuration reader's).
add_library(ema_igtl_frame STATIC frame_transform.cpp)
target_include_directories(ema_igtl_frame PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ema_igtl_frame PUBLIC Eigen3::Eigen PRIVATE ema_warnings)

if(NOT EMA_HAVE_IGTL)
  return()
endif()

# The decoding boundary: header and body checks and the library's unpacking; no sockets (the fuzzer's).
add_library(ema_igtl_decode STATIC igtl_decoder.cpp)
target_include_directories(ema_igtl_decode PUBLIC ${PROJECT_SOURCE_DIR})
# The library's headers are third-party code: included as system headers, so our warnings skip them.
target_include_directories(ema_igtl_decode SYSTEM PUBLIC ${OpenIGTLink_INCLUDE_DIRS})
target_link_libraries(ema_igtl_decode PUBLIC ema_igtl_frame OpenIGTLink Eigen3::Eigen PRIVATE ema_warnings)

# The sockets and the receiver thread: hal::PositionSource on the controller's side, the publisher on the
# tracker's. The lock-free hand-off is firmware/rt's SpscRing (header only, the standard library alone).
add_library(ema_igtl STATIC igtl_link.cpp igtl_position_source.cpp igtl_publisher.cpp)
target_link_libraries(ema_igtl PUBLIC ema_igtl_decode ema_clock_sync ema_hal ema_rt Threads::Threads PRIVATE ema_warnings)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(EMA_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
