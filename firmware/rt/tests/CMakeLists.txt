# firmware/rt/ unit tests. Timing is checked as behaviour (counts, flags), never as precise durations:
# the machines are shared and noisy.
ema_add_gtest(firmware_rt_unit_test
  SOURCES test_spsc_ring.cpp test_latency_histogram.cpp test_fixed_rate_runner.cpp test_telemetry_logger.cpp
  LIBS ema_rt)

# Own programs: a counting global operator new, and a seccomp filter on the loop thread. qemu-user refuses
# seccomp filters (they would filter the emulator's own system calls), so a cross build leaves that one out.
ema_add_gtest(firmware_rt_no_allocation_test SOURCES test_no_allocation.cpp LIBS ema_rt)
if(NOT CMAKE_CROSSCOMPILING)
  ema_add_gtest(firmware_rt_syscall_test SOURCES test_loop_syscalls.cpp LIBS ema_rt)
endif()

# The ring and the logger thread writing the run-log CSV of firmware/csv_log.hpp.
ema_add_gtest(firmware_rt_csv_test SOURCES test_csv_telemetry.cpp LIBS ema_rt ema_firmware)
