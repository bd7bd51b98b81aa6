#!/usr/bin/env bash
# Installs what the cross builds (presets aarch64 and armhf, README.md "Cross builds") need, from Debian's
# packages only: the cross compiler, qemu-user to run the target's tests on this machine, and the target's
# libraries from Debian's multiarch archive (dpkg --add-architecture). Eigen and CLI11 are header-only and
# architecture-independent: scripts/install-deps.sh installs them for every build.
# Idempotent: adds no architecture and installs nothing when everything is already present.
# Usage: scripts/install-cross-deps.sh [aarch64|armhf]...   (no argument: both)
set -euo pipefail

# The target's libraries, installed as PACKAGE:<debian arch>. A new dependency of the code goes here.
target_packages=(
  libc6 libstdc++6          # the C and C++ runtimes qemu-user loads from /lib/<triplet> and /usr/lib/<triplet>
  libtomlplusplus-dev       # toml++, found through the target's pkg-config folder
  libgtest-dev              # GoogleTest
  libsystemd-dev            # sd_notify (pkg-config libsystemd)
  libnl-route-3-dev         # the CAN link's settings over netlink (pkg-config libnl-route-3.0)
  libsqlite3-dev            # the event log (pkg-config sqlite3)
  libsodium-dev             # the position datagram's MAC and the event log's SHA-256 (pkg-config libsodium)
)
host_packages=(qemu-user-static)   # qemu-aarch64-static, qemu-arm-static: CMAKE_CROSSCOMPILING_EMULATOR

declare -A debian_arch=([aarch64]=arm64 [armhf]=armhf)
declare -A cross_compiler=([aarch64]=g++-aarch64-linux-gnu [armhf]=g++-arm-linux-gnueabihf)

targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(aarch64 armhf)

wanted=("${host_packages[@]}")
foreign=()
for t in "${targets[@]}"; do
  if [ -z "${debian_arch[$t]+set}" ]; then
    echo "install-cross-deps: unknown target '$t': allowed aarch64, armhf" >&2
    exit 2
  fi
  foreign+=("${debian_arch[$t]}")
  wanted+=("${cross_compiler[$t]}")
  for p in "${target_packages[@]}"; do wanted+=("$p:${debian_arch[$t]}"); done
done

missing_arch=()
for a in "${foreign[@]}"; do
  dpkg --print-foreign-architectures | grep -qx "$a" || missing_arch+=("$a")
done
missing=()
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing_arch[@]} -eq 0 ] && [ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-cross-deps: need root to install: ${missing_arch[*]} ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
for a in "${missing_arch[@]}"; do
  echo "install-cross-deps: adding the architecture $a" >&2
  $sudo dpkg --add-architecture "$a"
done
echo "install-cross-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get -o DPkg::Lock::Timeout=600 update -q
$sudo apt-get -o DPkg::Lock::Timeout=600 install -y -q --no-install-recommends "${missing[@]}"
