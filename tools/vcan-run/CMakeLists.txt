# tools/vcan-run/: runs a command with SocketCAN vcan interfaces up, natively or inside User-Mode Linux
# (scripts/vcan-run is its entry point). Built here: the XSTATE helper that UML 6.1 needs on hosts with
# a large XSTATE area (xstate-pad.c). vcan-run builds the helper itself with the host C compiler when
# run outside a build; VCAN_RUN_XSTATE_HELPER points it at this one instead.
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
