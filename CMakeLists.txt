cmake_minimum_required(VERSION 3.25)
project(ema_controller VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time controller firmware for an electromagnetic actuation system")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(EMA_WERROR "Treat warnings in the project's own code as errors" ON)
option(EMA_BUILD_TESTS "Build the unit, closed-loop and host-in-the-loop tests" ON)
option(EMA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(EMA_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(ProjectWarnings)
include(BoardBoundary)
include(Fuzzers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)
# The event log (firmware/event_log/): SQLite's C API.
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
# libsodium: the position datagram's MAC (drivers/udp/datagram_key.hpp) and the event log's SHA-256 of the
# configuration; through the target's pkg-config folder in a cross build.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED CONFIG)
# OpenIGTLink (the position source of drivers/igtl/): Debian's libopenigtlink-dev is built for the host only
# (it installs into /usr/lib, not a multiarch directory, so no arm64 or armhf copy can sit beside it). A
# cross build therefore has no OpenIGTLink: [can] position_source = "openigtlink" is refused there by name.
# EMA_WITH_IGTL=OFF builds a host the same way (the cross builds' configuration, checked on the host).
option(EMA_WITH_IGTL "build the OpenIGTLink position source (host builds; Debian has no cross library)" ON)
if(CMAKE_CROSSCOMPILING OR NOT EMA_WITH_IGTL)
  set(EMA_HAVE_IGTL OFF)
else()
  find_package(OpenIGTLink REQUIRED)
  set(EMA_HAVE_IGTL ON)
endif()

if(EMA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(EMA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(control)
add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(sim_hal)
add_subdirectory(firmware)
add_subdirectory(bench)
add_subdirectory(tools)
# Installing (and so CPack) does not build every target first: scripts/package.sh builds what the
# packages hold.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY TRUE)
add_subdirectory(packaging)
ema_check_board_boundary()
if(EMA_BUILD_FUZZERS)
  ema_write_fuzzer_list()
endif()
if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
