# CPack's Debian packages (included by packaging/CMakeLists.txt).
#
# - Version from git: a tag vX.Y.Z on HEAD gives X.Y.Z; N commits after it X.Y.Z+gitN.gHASH; with no
#   tag yet, the project's version as a pre-release, PROJECT_VERSION~gitN.gHASH (N commits in all), which
#   sorts before PROJECT_VERSION; ".dirty" when the tree has uncommitted changes. Native versions (no
#   Debian revision): the package is built from this source tree only. Outside a git checkout,
#   PROJECT_VERSION.
# - Architecture from the compiler's multiarch triplet (dpkg-architecture), so a cross build directory
#   packages arm64 or armhf, not the host's amd64.
# - Dependencies from dpkg-shlibdeps (scripts/package.sh points it at the target architecture).
# - changelog.gz and copyright under /usr/share/doc/<package>, as lintian wants them for native packages.

find_package(Git QUIET)
set(EMA_DEB_VERSION ${PROJECT_VERSION})
set(EMA_GIT_COMMIT "")
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --tags --match "v[0-9]*" --long --dirty=-dirty
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE describe RESULT_VARIABLE tagged
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE EMA_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(tagged EQUAL 0 AND describe MATCHES "^v([0-9][0-9.]*)-([0-9]+)-g([0-9a-f]+)(-dirty)?$")
    set(EMA_DEB_VERSION ${CMAKE_MATCH_1})
    if(NOT CMAKE_MATCH_2 EQUAL 0)
      string(APPEND EMA_DEB_VERSION "+git${CMAKE_MATCH_2}.g${CMAKE_MATCH_3}")
    endif()
  else()
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-list --count HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    OUTPUT_VARIABLE count OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(EMA_DEB_VERSION "${PROJECT_VERSION}~git${count}.g${EMA_GIT_COMMIT}")
  endif()
  if(changes)
    string(APPEND EMA_DEB_VERSION ".dirty")
  endif()
  # A build configures again when HEAD moves (a commit, a checkout), so the version follows it; a
  # worktree's .git is a file, so git names the files.
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --symbolic-full-name HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE head_ref OUTPUT_STRIP_TRAILING_WHITESPACE)
  foreach(ref HEAD ${head_ref})
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --path-format=absolute --git-path ${ref}
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE ref_file OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(EXISTS "${ref_file}")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${ref_file}")
    endif()
  endforeach()
endif()

# Maintainer: the committer of HEAD unless given.
set(EMA_PACKAGE_MAINTAINER "" CACHE STRING "Maintainer field of the packages (default: the committer of HEAD)")
set(maintainer "${EMA_PACKAGE_MAINTAINER}")
if(NOT maintainer AND GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} log -1 "--format=%cn <%ce>" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE maintainer OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
if(NOT maintainer)
  message(FATAL_ERROR "EMA_PACKAGE_MAINTAINER: empty and no git committer to take it from; "
                      "give -DEMA_PACKAGE_MAINTAINER=\"Name <address>\"")
endif()

execute_process(COMMAND dpkg-architecture -t ${CMAKE_LIBRARY_ARCHITECTURE} -qDEB_HOST_ARCH
                OUTPUT_VARIABLE EMA_DEB_ARCH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set(EMA_DEB_TRIPLET "${CMAKE_LIBRARY_ARCHITECTURE}" CACHE INTERNAL "Multiarch triplet of the compiler (tests/packaging/)")
set(EMA_DEB_ARCH "${EMA_DEB_ARCH}" CACHE INTERNAL "Debian architecture of the packages (scripts/package.sh)")
if(NOT EMA_DEB_ARCH)
  message(WARNING "packaging: no Debian architecture for the compiler's triplet \"${CMAKE_LIBRARY_ARCHITECTURE}\" "
                  "(dpkg-architecture from dpkg-dev); the packages cannot be built")
endif()

# changelog.gz (gzip -9n: reproducible), copyright and the manual pages for each package, from packaging/debian/.
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} log -1 --format=%cD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE EMA_CHANGELOG_DATE OUTPUT_STRIP_TRAILING_WHITESPACE)
else()
  string(TIMESTAMP EMA_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
endif()
set(EMA_DEB_MAINTAINER "${maintainer}")
foreach(pkg ema-controller ema-bench-sim)
  set(EMA_DEB_PACKAGE ${pkg})
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/doc/${pkg})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/debian/changelog.in ${dir}/changelog @ONLY)
  add_custom_command(OUTPUT ${dir}/changelog.gz COMMAND gzip -9nf -k ${dir}/changelog
                     DEPENDS ${dir}/changelog VERBATIM)
  list(APPEND EMA_CHANGELOGS ${dir}/changelog.gz)
endforeach()
# The manual pages, compressed the same way.
foreach(page ema-controller ema-can-link emactl ema-bench-sim)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/man/${page}.1.gz)
  add_custom_command(OUTPUT ${out} COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/man
                     COMMAND gzip -9n -c ${CMAKE_CURRENT_SOURCE_DIR}/man/${page}.1 > ${out}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/man/${page}.1)
  list(APPEND EMA_CHANGELOGS ${out})
endforeach()
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/man/ema-controller.1.gz ${CMAKE_CURRENT_BINARY_DIR}/man/ema-can-link.1.gz
              ${CMAKE_CURRENT_BINARY_DIR}/man/emactl.1.gz
        DESTINATION share/man/man1 COMPONENT controller)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/man/ema-bench-sim.1.gz DESTINATION share/man/man1 COMPONENT bench)
add_custom_target(ema_deb_changelogs ALL DEPENDS ${EMA_CHANGELOGS})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/doc/ema-controller/changelog.gz debian/copyright
        DESTINATION share/doc/ema-controller COMPONENT controller)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/doc/ema-bench-sim/changelog.gz debian/copyright
        DESTINATION share/doc/ema-bench-sim COMPONENT bench)

# DEBIAN/conffiles of the controller package, and its maintainer scripts (the service user, the units).
string(REPLACE ";" "\n" conffiles "${EMA_CONFFILES}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/control/conffiles "${conffiles}\n")
foreach(script postinst prerm postrm)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/debian/${script} ${CMAKE_CURRENT_BINARY_DIR}/control/${script}
                 COPYONLY FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                 WORLD_READ WORLD_EXECUTE)
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ema-controller)
set(CPACK_PACKAGE_VERSION ${EMA_DEB_VERSION})
set(CPACK_PACKAGE_VENDOR "EMA controller project")
set(CPACK_PACKAGE_CONTACT "${maintainer}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/packages)  # scripts/package.sh copies them to out/packages/
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL controller bench)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${maintainer}")
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${EMA_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "")
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)

set(CPACK_DEBIAN_CONTROLLER_PACKAGE_NAME ema-controller)
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_DEPENDS "iproute2, systemd")
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_SUGGESTS "can-utils")
set(CPACK_COMPONENT_CONTROLLER_DESCRIPTION
    "real-time controller of an electromagnetic actuation system
 The controller of the coils that steer a magnetic microrobot: a fixed-rate
 loop that reads the robot's position and the operator's joystick, computes the
 field gradient with a globally linearizing control law, caps it and sends the
 coil currents to the coil drivers over SocketCAN, supervising them. Ships the
 systemd service ema-controller.service, the CAN link bring-up
 ema-can-link.service, the bench configurations under /etc/ema-controller and
 the DBC of the coil-driver protocol.")
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_BINARY_DIR}/control/conffiles ${CMAKE_CURRENT_BINARY_DIR}/control/postinst
    ${CMAKE_CURRENT_BINARY_DIR}/control/prerm ${CMAKE_CURRENT_BINARY_DIR}/control/postrm)
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_BENCH_PACKAGE_NAME ema-bench-sim)
set(CPACK_COMPONENT_BENCH_DESCRIPTION
    "emulated coil-driver bench for the EMA controller
 ema-bench-sim emulates the coil driver nodes, the field stage, the plant and
 the tracker of an electromagnetic actuation bench on a SocketCAN interface
 (vcan or a real bus), with fault injection, for testing ema-controller
 before real hardware. For test benches, not for the controller board.")

include(CPack)
