# tools/monitor/: ema-monitor, the live view (docs/telemetry.md). civetweb (Debian) serves the page and the
# WebSocket; the plotting library (uPlot, pinned in web/package-lock.json) comes from the npm registry at
# build time and is installed with the page, which loads nothing from anywhere else.
# Debian's civetweb CMake package also imports the civetweb server program, which libcivetweb-dev does not
# ship (find_package fails on it): take the library and its header directly.
# A cross build makes the monitor only where the target's civetweb is installed (scripts/install-cross-deps.sh
# does not install it): the board's controller does not need it, and the host build always has it.
if(CMAKE_CROSSCOMPILING)
  find_library(EMA_CIVETWEB_LIBRARY civetweb)
  find_path(EMA_CIVETWEB_INCLUDE civetweb.h)
  if(NOT EMA_CIVETWEB_LIBRARY OR NOT EMA_CIVETWEB_INCLUDE)
    message(STATUS "ema-monitor: no civetweb for ${CMAKE_LIBRARY_ARCHITECTURE}: not built in this cross build")
    return()
  endif()
endif()
find_library(EMA_CIVETWEB_LIBRARY civetweb REQUIRED)
find_path(EMA_CIVETWEB_INCLUDE civetweb.h REQUIRED)
find_program(EMA_NPM npm REQUIRED)

add_library(ema_monitor STATIC datagram_json.cpp monitor_options.cpp stream_receiver.cpp web_server.cpp)
target_include_directories(ema_monitor PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(ema_monitor SYSTEM PRIVATE ${EMA_CIVETWEB_INCLUDE})
target_link_libraries(ema_monitor PUBLIC ema_telemetry_datagram ema_firmware ${EMA_CIVETWEB_LIBRARY} CLI11::CLI11
                      Threads::Threads PRIVATE ema_warnings)

add_executable(ema-monitor main.cpp)
target_link_libraries(ema-monitor PRIVATE ema_monitor ema_warnings)

# The page's folder beside the executable: our files, and the plotting library from npm ci (the lock file
# pins its version and checksum).
set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
set(www_dir ${CMAKE_CURRENT_BINARY_DIR}/www)
set(uplot_dist ${npm_dir}/node_modules/uplot/dist)
add_custom_command(
  OUTPUT ${uplot_dist}/uPlot.iife.min.js ${uplot_dist}/uPlot.min.css
  COMMAND ${CMAKE_COMMAND} -E make_directory ${npm_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/web/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/web/package-lock.json ${npm_dir}
  COMMAND ${EMA_NPM} ci --prefix ${npm_dir} --ignore-scripts --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${uplot_dist}/uPlot.iife.min.js ${uplot_dist}/uPlot.min.css
  DEPENDS web/package.json web/package-lock.json
  COMMENT "npm ci: the plotting library of ema-monitor's page (web/package-lock.json)"
  VERBATIM)
set(page_files index.html monitor.js monitor.css)
set(www_outputs)
foreach(f IN LISTS page_files)
  add_custom_command(OUTPUT ${www_dir}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/www/${f} ${www_dir}/${f}
                     DEPENDS www/${f} VERBATIM)
  list(APPEND www_outputs ${www_dir}/${f})
endforeach()
foreach(f uPlot.iife.min.js uPlot.min.css)
  add_custom_command(OUTPUT ${www_dir}/vendor/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${uplot_dist}/${f} ${www_dir}/vendor/${f}
                     DEPENDS ${uplot_dist}/${f} VERBATIM)
  list(APPEND www_outputs ${www_dir}/vendor/${f})
endforeach()
add_custom_target(ema_monitor_www ALL DEPENDS ${www_outputs})
add_dependencies(ema-monitor ema_monitor_www)

install(TARGETS ema-monitor RUNTIME DESTINATION bin COMPONENT monitor)
install(DIRECTORY ${www_dir}/ DESTINATION share/ema-monitor/www COMPONENT monitor)
install(FILES ${npm_dir}/node_modules/uplot/LICENSE DESTINATION share/ema-monitor/www/vendor RENAME uPlot.LICENSE
        COMPONENT monitor OPTIONAL)

# The tests start the programs and a browser on this machine: host builds only.
if(EMA_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(tests)
endif()
