# tools/vcan-run/: runs a command with SocketCAN vcan interfaces up, natively or inside User-Mode Linux
# (scripts/vcan-run is its entry point). Built here: the XSTATE helper that UML 6.1 needs on hosts with
# a large XSTATE area (xstate-pad.c), and the tool's tests. vcan-run builds the helper itself with the
# host C compiler when run outside a build; VCAN_RUN_XSTATE_HELPER points it at this one instead.
#
# The helper runs on the build host beside UML, so a cross build has nothing to build here.
if(CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  return()
endif()

enable_language(C)

set(vcan_run_c_warnings -Wall -Wextra -Wpedantic -Wshadow -Wcast-align -Wformat=2 -Wimplicit-fallthrough
    -Wmissing-prototypes -Wstrict-prototypes -Wnull-dereference)
if(EMA_WERROR)
  list(APPEND vcan_run_c_warnings -Werror)
endif()

# LD_PRELOAD object for the UML process: xstate-pad.so, as vcan-run names the one it builds.
add_library(vcan_run_xstate_pad MODULE xstate-pad.c)
set_target_properties(vcan_run_xstate_pad PROPERTIES PREFIX "" OUTPUT_NAME xstate-pad
                      C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS ON)
target_compile_options(vcan_run_xstate_pad PRIVATE ${vcan_run_c_warnings})
target_link_libraries(vcan_run_xstate_pad PRIVATE ${CMAKE_DL_LIBS})

if(NOT EMA_BUILD_TESTS)
  return()
endif()

# The helper against the host kernel's ptrace, preloaded as in UML.
add_executable(vcan_run_xstate_pad_test tests/xstate_pad_test.c)
set_target_properties(vcan_run_xstate_pad_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS ON)
target_compile_options(vcan_run_xstate_pad_test PRIVATE ${vcan_run_c_warnings})
add_dependencies(vcan_run_xstate_pad_test vcan_run_xstate_pad)
add_test(NAME tools.vcan_run.xstate_pad COMMAND vcan_run_xstate_pad_test)
set_tests_properties(tools.vcan_run.xstate_pad PROPERTIES
  ENVIRONMENT "LD_PRELOAD=$<TARGET_FILE:vcan_run_xstate_pad>" SKIP_RETURN_CODE 77 TIMEOUT 30)

# The tool itself (tests/vcan_run_test.sh). Option and host checks take milliseconds; each uml_* case
# boots User-Mode Linux once (about 4 s on an idle machine; each has its own kernel, so they may run
# in parallel with each other and with the vcan tests).
foreach(case help bad_mode no_command bad_interface bad_values host_failure native_refused)
  add_test(NAME tools.vcan_run.${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/vcan_run_test.sh ${case})
  set_tests_properties(tools.vcan_run.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 30)
endforeach()
foreach(case uml_exit_status uml_timeout uml_guest_failure uml_interfaces uml_stdio_cwd)
  add_test(NAME tools.vcan_run.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/vcan_run_test.sh ${case}
                   $<TARGET_FILE:vcan_run_xstate_pad>)
  set_tests_properties(tools.vcan_run.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()

find_program(SHELLCHECK_EXECUTABLE shellcheck)
if(SHELLCHECK_EXECUTABLE)
  add_test(NAME tools.vcan_run.shellcheck
           COMMAND ${SHELLCHECK_EXECUTABLE} -x vcan-run guest-init tests/vcan_run_test.sh
                   ${PROJECT_SOURCE_DIR}/scripts/vcan-run
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()
