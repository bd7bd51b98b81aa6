# Cross build for 64-bit ARM boards (Raspberry Pi CM4 with a 64-bit OS, i.MX8) with Debian's cross
# compiler and the target's libraries from Debian's arm64 multiarch packages, installed by
# scripts/install-cross-deps.sh (README.md, Cross builds).
# Usage: cmake --preset aarch64 (or cmake -S . -B build/aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-linux-gnu.cmake)
set(EMA_CROSS_TRIPLET aarch64-linux-gnu)
set(EMA_CROSS_QEMU qemu-aarch64-static)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/debian-multiarch.cmake)
