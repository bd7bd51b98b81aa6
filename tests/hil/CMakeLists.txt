# tests/hil/: host-in-the-loop tests over a real vcan (natively, or inside User-Mode Linux).
add_test(NAME hil.vcan_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vcan_smoke_test.sh)
set_tests_properties(hil.vcan_smoke PROPERTIES TIMEOUT 300)

# The supervisor's fault bits and their names, written by the firmware's own code (fault_bits_main.cpp)
# into the build directory, where hil_test.sh points the checkers at it: they hold no copy of
# firmware/supervisor.hpp.
add_executable(ema-hil-fault-bits fault_bits_main.cpp)
target_link_libraries(ema-hil-fault-bits PRIVATE ema_firmware ema_warnings)
set(EMA_HIL_FAULT_BITS ${CMAKE_CURRENT_BINARY_DIR}/fault_bits.json)
add_custom_command(OUTPUT ${EMA_HIL_FAULT_BITS}
                   COMMAND ema-hil-fault-bits ${EMA_HIL_FAULT_BITS}
                   DEPENDS ema-hil-fault-bits
                   COMMENT "Writing the supervisor's fault bits for the HIL checkers"
                   VERBATIM)
add_custom_target(ema_hil_fault_bits ALL DEPENDS ${EMA_HIL_FAULT_BITS})
# The table as the checkers load it: every bit they use is named there, one bit each, and no name they
# look for in a summary is part of another name.
add_test(NAME hil.fault_bits COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/hil_check.py fault_bits)
set_tests_properties(hil.fault_bits PROPERTIES ENVIRONMENT "HIL_FAULT_BITS=${EMA_HIL_FAULT_BITS}")

# ema-controller and ema-bench-sim as separate processes over vcan0 on the feasible scenario
# (config/hil_feasible_eq29_1d.toml); each case is one vcan-run (one UML boot) and judges its own capture
# with hil_check.py (the judgements are in hilcheck/, one module per case). About 15-25 s each.
# states: the operator on the evdev joystick (a FIFO of struct input_event), two runs judged by
# hil_states_check.py, about 25-40 s.
# tracker_clock: the tracking computer on its own clock (offset, drift, a step) against synchronized clocks,
# two 10 s runs judged by hilcheck/tracker_clock.py (docs/clock-sync.md), about 35 s.
# chaos: the short form of the chaos run (every fault kind once, about 40 s of closed loop; the long form,
# 10 minutes, is `hil_test.sh chaos-long BUILD_DIR`, docs/hil.md).
set(EMA_HIL_CASES tracking dbc kill heartbeat faults bench_faults supervisor_faults bad_input states foreign_sender
    flood chaos tracker_clock)
if(EMA_HAVE_IGTL)
  list(APPEND EMA_HIL_CASES igtl)  # the tracker on OpenIGTLink (docs/openigtlink.md)
endif()
foreach(case IN LISTS EMA_HIL_CASES)
  add_test(NAME hil.${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.sh ${case} ${PROJECT_BINARY_DIR})
  # Natively all cases share the host's vcan0 and UDP port: one at a time. RUN_SERIAL: nothing else of
  # the suite beside them (the fuzzers take both cores), since their checks read the timing of two
  # processes that share one virtual CPU inside User-Mode Linux.
  set_tests_properties(hil.${case} PROPERTIES TIMEOUT 300 RESOURCE_LOCK ema_vcan0 RUN_SERIAL TRUE)
endforeach()

# The chaos judge can fail: captures and logs written by the protocol's layout, edited to break each
# invariant (tests/hil/test_chaos_judge.py). No HIL run; under a second.
add_test(NAME hil.chaos_judge COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_chaos_judge.py)
set_tests_properties(hil.chaos_judge PROPERTIES ENVIRONMENT "HIL_FAULT_BITS=${EMA_HIL_FAULT_BITS}")

# The systemd notification protocol of ema-controller for real (tests/hil/notify_test.py): READY only
# after the drivers answered, WATCHDOG pings only while the loop cycles (its thread stopped alone by
# ptrace), STOPPING at shutdown. One vcan-run, about 15-40 s.
add_test(NAME hil.notify COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/notify_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(hil.notify PROPERTIES TIMEOUT 300 RESOURCE_LOCK ema_vcan0 RUN_SERIAL TRUE)

# A restart after a crash comes up disarmed (hil_test.sh restart, judged by hil_restart_check.py): the
# controller SIGKILLed while tracking, started again with the deadman held, must command zero current
# until the deadman is released and pressed again. The kill leaves the drivers latched by their setpoint
# watchdog (STOPPED, flags 0x0120); the restarted controller resets them at its start
# (docs/can-protocol.md, NMT states), with no operator reset.
add_test(NAME hil.restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.sh restart ${PROJECT_BINARY_DIR})
set_tests_properties(hil.restart PROPERTIES TIMEOUT 300 RESOURCE_LOCK ema_vcan0 RUN_SERIAL TRUE)

# Bench commissioning (tests/hil/emactl_test.sh, judged by emactl_check.py): emactl scan, wiring-check,
# coil-test and calibrate against ema-bench-sim emulating benches that differ from their configuration
# (config/hil_commissioning_3d.toml, tests/hil/emactl/*.toml), and the safety rules (SIGINT, --arm,
# another controller, the commissioning limit). One vcan-run for the nine cases, about 70 s.
add_test(NAME hil.emactl COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/emactl_test.sh ${PROJECT_BINARY_DIR})
# TIMEOUT: about 70 s alone; seen at 280 s on this 2-core host with load 10 from two other builds.
set_tests_properties(hil.emactl PROPERTIES TIMEOUT 600 RESOURCE_LOCK ema_vcan0 RUN_SERIAL TRUE)
