# cmake -DROOT=<source tree> -P CheckBoardIncludes.cmake
#
# Fails when code that runs on the board includes the simulation or the emulated bench. Board code is
# every source and header under control/, hal/, drivers/ and firmware/, except the simulated wiring
# (firmware/sim/), ema-controller's main (firmware/main.cpp: the one place that composes the board's
# wiring with the simulation's), and the tests, benchmarks and fuzzers that sit beside a library.
# Forbidden includes: sim_hal/, bench/, firmware/sim/, tools/.
if(NOT ROOT)
  message(FATAL_ERROR "CheckBoardIncludes: give -DROOT=<source tree>")
endif()
set(violations "")
foreach(room control hal drivers firmware)
  file(GLOB_RECURSE files RELATIVE "${ROOT}" "${ROOT}/${room}/*.hpp" "${ROOT}/${room}/*.cpp" "${ROOT}/${room}/*.h")
  foreach(f IN LISTS files)
    if(f MATCHES "(^|/)(tests|benchmarks|fuzz)/" OR f MATCHES "^firmware/sim/" OR f STREQUAL "firmware/main.cpp")
      continue()
    endif()
    file(STRINGS "${ROOT}/${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<](sim_hal|bench|firmware/sim|tools)/")
    foreach(line IN LISTS lines)
      string(STRIP "${line}" line)
      string(APPEND violations "\n  ${f}: ${line}")
    endforeach()
  endforeach()
endforeach()
if(violations)
  message(FATAL_ERROR "board code includes the simulation or the emulated bench (the composing executable "
                      "or firmware/sim/ may; a board library may not):${violations}")
endif()
