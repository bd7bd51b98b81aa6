# firmware/system_check/ tests: each check on folders of real files laid out like /sys and /proc, real
# sockets, FIFOs and netlink; the executable's lines and exit statuses on the host and over a real vcan.
ema_add_gtest(firmware_system_check_test
  SOURCES test_can_link_check.cpp test_check_line.cpp test_cpu_check.cpp test_io_check.cpp test_kernel_check.cpp
          test_limits_check.cpp test_sysfs.cpp
  LIBS ema_system_check)

# The rest runs the executable against the build machine's own kernel, limits and CAN interfaces
# (natively or inside User-Mode Linux, which runs the host's binaries): a host build's tests. A cross
# build runs the checks above under qemu-user.
if(CMAKE_CROSSCOMPILING)
  return()
endif()

# ema-controller --check-system as a process: the host without a CAN interface (a missing interface, a
# refused priority, usage errors), and inside scripts/vcan-run (a vcan0 up, then down, a busy port; then
# the kernel's slcan driver on a pseudo terminal: a CAN device with bit timing, right and wrong). About
# 30 s, most of it booting User-Mode Linux.
add_test(NAME system_check.executable
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_system_test.py host
                 $<TARGET_FILE:ema-controller> ${PROJECT_SOURCE_DIR}/config)
add_test(NAME system_check.vcan
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/vcan-run --interfaces vcan0 --
                 /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_system_test.py vcan
                 $<TARGET_FILE:ema-controller> ${PROJECT_SOURCE_DIR}/config)
# Natively it sets the host's vcan0 down for a moment: not beside the other users of vcan0.
set_tests_properties(system_check.vcan PROPERTIES TIMEOUT 300 RESOURCE_LOCK ema_vcan0)
