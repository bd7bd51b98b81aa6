# Cross build for 32-bit ARM boards (BeagleBone, Raspberry Pi with a 32-bit OS) with Debian's cross
# compiler and the target's libraries from Debian's armhf multiarch packages, installed by
# scripts/install-cross-deps.sh (README.md, Cross builds).
# Usage: cmake --preset armhf (or cmake -S . -B build/armhf -DCMAKE_TOOLCHAIN_FILE=toolchains/arm-linux-gnueabihf.cmake)
set(EMA_CROSS_TRIPLET arm-linux-gnueabihf)
set(EMA_CROSS_QEMU qemu-arm-static)
set(CMAKE_SYSTEM_PROCESSOR arm)
include(${CMAKE_CURRENT_LIST_DIR}/debian-multiarch.cmake)
