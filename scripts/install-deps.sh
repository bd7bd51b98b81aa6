#!/usr/bin/env bash
# Installs what building, running and testing the project needs, from Debian's packages only.
# Idempotent: installs nothing when every package is already present. Needs root (or sudo) to install.
set -euo pipefail

packages=(
  build-essential cmake pkg-config clang         # compilers; clang for the libFuzzer targets
  libeigen3-dev libtomlplusplus-dev              # Eigen 3.4, toml++
  libgtest-dev libbenchmark-dev                  # GoogleTest, Google Benchmark
  libcli11-dev                                   # CLI11, the command lines
  libsodium-dev                                  # libsodium: the position datagram's MAC, the event log's SHA-256
  libnl-route-3-dev                              # libnl-route-3: the CAN link's netlink (--check-system)
  python3 python3-matplotlib python3-numpy       # the plot script (/usr/bin/python3)
  python3-can python3-canmatrix                  # independent DBC readers for the CAN cross-check
  user-mode-linux kmod iproute2 can-utils        # a real vcan where the host kernel has no CAN
  rt-tests                                       # cyclictest, the reference of scripts/loop-timing.sh
  lintian dpkg-dev                               # the packages: lintian, dpkg-shlibdeps, dpkg-architecture
  libsystemd-dev                                 # sd_notify, the service manager's protocol
  libsqlite3-dev sqlite3                         # the event log (docs/event-log.md); sqlite3 to query it
  systemd                                        # systemd-analyze: the units verified and scored
  libcivetweb-dev                                # civetweb: ema-monitor's HTTP and WebSocket server
  chromium chromium-driver python3-selenium      # the live view's test in a real headless browser
  python3-pil                                    # its screenshot's plot areas checked for content
  libopenigtlink-dev openigtlink-examples        # OpenIGTLink 1.11: the position source; its examples, tested against
)
# npm fetches the page's plotting library at build time (tools/monitor/web/package-lock.json). Debian's
# npm package, unless an npm is already on the PATH (a Node.js installed another way conflicts with it).
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
