# tests/packaging/: the packages, the units and the CAN link bring-up as they are installed.
# The units as systemd reads them (systemd-analyze verify; security: exposure bound and allow list).
foreach(mode verify security)
  add_test(NAME packaging.unit_${mode}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/unit_check.py ${PROJECT_BINARY_DIR} ${mode})
endforeach()
# Both packages from CPack: names, architecture, git version, shlibdeps, contents, conffiles, lintian.
# About 20 s of CPU (CPack with dpkg-shlibdeps and xz, then lintian).
add_test(NAME packaging.deb COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deb_check.py ${PROJECT_BINARY_DIR})
set_tests_properties(packaging.deb PROPERTIES TIMEOUT 600)
# ema-can-link and ema-can-link-up on the packaged board configuration.
add_test(NAME packaging.can_link
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/can_link_test.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:ema-can-link>)
