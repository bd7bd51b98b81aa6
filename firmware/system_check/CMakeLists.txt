# firmware/system_check/: the board's pre-flight, ema-controller --check-system (README.md, "Pre-flight on
# the board"). Each check is a function of its inputs (a root folder for /sys, /proc and /dev, or facts
# read once), so the tests run them on folders they build; the CAN link is read with libnl-route-3.
pkg_check_modules(LIBNL_ROUTE REQUIRED IMPORTED_TARGET libnl-route-3.0)

add_library(ema_system_check STATIC
  can_link_check.cpp
  can_link_facts.cpp
  check_line.cpp
  clock_check.cpp
  cpu_check.cpp
  io_check.cpp
  kernel_check.cpp
  limits_check.cpp
  sysfs.cpp
  system_check.cpp
)
target_link_libraries(ema_system_check PUBLIC ema_firmware PRIVATE PkgConfig::LIBNL_ROUTE ema_warnings)

if(EMA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
