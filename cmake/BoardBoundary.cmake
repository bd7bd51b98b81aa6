# The line between what runs on the board and what simulates or emulates it (README.md, Layout).
#
# - Every build runs cmake/CheckBoardIncludes.cmake over the board's sources: an include of sim_hal/,
#   bench/, firmware/sim/ or tools/ from board code fails the build, naming the file and the line.
# - At configure time no board library may link, directly or through another library, the simulator, the
#   emulated bench or a tool.

set(EMA_BOARD_LIBRARIES ema_control ema_hal ema_can_protocol ema_can_socket ema_udp_datagram ema_udp
    ema_clock_sync ema_igtl_frame ema_igtl_decode ema_igtl
    ema_input_decode ema_input ema_rt ema_firmware ema_firmware_can ema_event_log ema_system_check)
set(EMA_NOT_ON_BOARD ema_sim_hal ema_firmware_sim ema_bench ema_bench_sim ema_compare)

function(_ema_link_closure target out)
  set(seen ${${out}})
  foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(libs ${target} ${prop})
    if(NOT libs)
      continue()
    endif()
    foreach(lib IN LISTS libs)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
      if(TARGET ${lib} AND NOT lib IN_LIST seen)
        list(APPEND seen ${lib})
        _ema_link_closure(${lib} seen)
      endif()
    endforeach()
  endforeach()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

function(ema_check_board_boundary)
  foreach(board IN LISTS EMA_BOARD_LIBRARIES)
    if(NOT TARGET ${board})
      continue()  # not part of this build (the OpenIGTLink libraries in a cross build)
    endif()
    set(closure "")
    _ema_link_closure(${board} closure)
    foreach(lib IN LISTS EMA_NOT_ON_BOARD)
      if(lib IN_LIST closure)
        message(FATAL_ERROR "board library ${board} links ${lib}: the board's code must not depend on the "
                            "simulation, the emulated bench or a tool (cmake/BoardBoundary.cmake)")
      endif()
    endforeach()
  endforeach()
  add_custom_target(ema_board_includes ALL
    COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckBoardIncludes.cmake
    COMMENT "Checking that board code includes neither the simulation nor the emulated bench"
    VERBATIM)
  if(EMA_BUILD_TESTS)
    add_test(NAME build.board_includes_check_refuses_a_simulation_include
             COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/tests/board_includes_test.sh
                     ${CMAKE_COMMAND} ${PROJECT_SOURCE_DIR}/cmake/CheckBoardIncludes.cmake)
  endif()
endfunction()
