# packaging/: what the packages install besides the executables (the systemd units, the CAN link
# bring-up, the service user, the udev rule, the configurations, the DBC, the documents), and CPack's
# Debian packages: ema-controller (the board) and ema-bench-sim (test benches). scripts/package.sh
# builds them into out/packages/.
#
# Paths are Debian 12's: units in /lib/systemd/system and udev rules in /lib/udev/rules.d (not yet moved
# to /usr there), sysusers.d and sysctl.d under /usr/lib.
set(EMA_DOC_DIR share/doc/ema-controller)
set(EMA_LIBEXEC_DIR lib/ema-controller)

install(FILES systemd/ema-controller.service systemd/ema-can-link.service
        DESTINATION /lib/systemd/system COMPONENT controller)
install(PROGRAMS can-link/ema-can-link-up DESTINATION ${EMA_LIBEXEC_DIR} COMPONENT controller)
install(FILES sysusers/ema-controller.conf DESTINATION lib/sysusers.d COMPONENT controller)
install(FILES sysctl/60-ema-controller.conf DESTINATION lib/sysctl.d COMPONENT controller)
install(FILES udev/60-ema-controller.rules DESTINATION /lib/udev/rules.d COMPONENT controller)

# The bench configurations and the board's own, under /etc as conffiles (listed in DEBIAN/conffiles).
file(GLOB EMA_BENCH_CONFIGS ${PROJECT_SOURCE_DIR}/config/*.toml)
set(EMA_CONFFILES /etc/ema-controller/controller.toml)
foreach(f IN LISTS EMA_BENCH_CONFIGS)
  get_filename_component(name ${f} NAME)
  list(APPEND EMA_CONFFILES /etc/ema-controller/${name})
endforeach()
install(FILES config/controller.toml ${EMA_BENCH_CONFIGS} DESTINATION /etc/ema-controller COMPONENT controller)

# The DBC for the bench engineer's CAN tools, and the documents the programs and units point at.
install(FILES ${PROJECT_SOURCE_DIR}/drivers/can/ema_coils.dbc DESTINATION share/ema-controller COMPONENT controller)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/can-protocol.md
              ${PROJECT_SOURCE_DIR}/docs/physics.md ${PROJECT_SOURCE_DIR}/docs/position-datagram.md
        DESTINATION ${EMA_DOC_DIR} COMPONENT controller)
install(FILES ${PROJECT_SOURCE_DIR}/docs/hil.md DESTINATION share/doc/ema-bench-sim COMPONENT bench)

include(${CMAKE_CURRENT_SOURCE_DIR}/deb.cmake)
