# The part both board toolchains share (included by aarch64-linux-gnu.cmake and arm-linux-gnueabihf.cmake,
# which set EMA_CROSS_TRIPLET, EMA_CROSS_QEMU and CMAKE_SYSTEM_PROCESSOR first).
#
# Debian's multiarch layout is the sysroot: the target's libraries, headers, CMake packages and pkg-config
# files live in this machine's own / under the triplet's folders (/usr/lib/<triplet>, /usr/include/<triplet>,
# from PACKAGE:arm64 or PACKAGE:armhf), and the cross compiler searches them; CMake finds packages there
# through CMAKE_LIBRARY_ARCHITECTURE, which it takes from the compiler.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${EMA_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${EMA_CROSS_TRIPLET}-g++)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# pkg-config reads the target's .pc files only, never the build machine's (/usr/lib/x86_64-linux-gnu):
# /usr/share/pkgconfig holds the architecture-independent ones (Eigen).
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${EMA_CROSS_TRIPLET}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "")

# Cross-built tests run on this machine under qemu-user. No -L: qemu then loads the target's own loader,
# /lib/ld-linux-*.so.*, from the same libc6:<arch> package as the libc it loads, and the program runs as
# on the board. (-L /usr/<triplet> would pair the cross compiler's loader, built from another glibc
# upload, with the multiarch libc: threads then hang on aarch64 and crash on armhf.)
find_program(EMA_CROSS_EMULATOR ${EMA_CROSS_QEMU})
if(NOT EMA_CROSS_EMULATOR)
  message(FATAL_ERROR "${EMA_CROSS_QEMU} not found: the cross build runs its tests under qemu-user "
                      "(bash scripts/install-cross-deps.sh installs it)")
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR ${EMA_CROSS_EMULATOR})
