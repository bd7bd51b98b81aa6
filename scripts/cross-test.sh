#!/usr/bin/env bash
# Cross build for one board architecture and its tests under qemu-user (README.md, Cross builds): installs
# what is missing (scripts/install-cross-deps.sh), configures and builds the preset (Release, -Werror) and
# runs ctest --preset ARCH, which registers only the tests that can run under the emulator.
# Usage: bash scripts/cross-test.sh aarch64|armhf
set -euo pipefail
cd "$(dirname "$0")/.."
arch=${1:-}
case "$arch" in
  aarch64 | armhf) ;;
  *)
    echo "usage: bash scripts/cross-test.sh aarch64|armhf (got '${arch}')" >&2
    exit 2
    ;;
esac
bash scripts/install-cross-deps.sh "$arch"
cmake --preset "$arch" >/dev/null
cmake --build --preset "$arch" -j"$(nproc)"
ctest --preset "$arch"
