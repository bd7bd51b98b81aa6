#!/usr/bin/env bash
# Builds the Debian packages ema-controller and ema-bench-sim into out/packages/ (packaging/).
#
#   bash scripts/package.sh [PRESET]      PRESET: a configure preset (default release; aarch64, armhf cross)
#
# Configures the preset (the version comes from git at configure time), builds only what the packages
# hold, and runs CPack in the preset's build directory. dpkg-shlibdeps computes the dependencies for the
# build's own architecture: DEB_HOST_ARCH is set to it, so a cross build finds the target's libraries
# (the multiarch :arm64 / :armhf packages, installed by scripts/install-cross-deps.sh) and the target's
# objdump. Prints the packages' paths.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
bash scripts/install-deps.sh
# A cross preset also needs its compiler and the target's libraries (idempotent).
case $preset in aarch64 | armhf) bash scripts/install-cross-deps.sh "$preset" ;; esac

cmake --preset "$preset" >/dev/null
build=$(cmake --preset "$preset" -N 2>/dev/null | sed -n 's/^ *binaryDir *= *//p')
[[ -n $build ]] || build=build/$preset
cmake --build "$build" --target ema-controller ema-can-link emactl ema-bench-sim ema_deb_changelogs -j"${JOBS:-2}"
arch=$(sed -n 's/^EMA_DEB_ARCH:INTERNAL=//p' "$build/CMakeCache.txt")
[[ -n $arch ]] || { echo "package.sh: $build: no Debian architecture (see the configure warning)" >&2; exit 1; }
rm -rf "$build/packages"
(cd "$build" && DEB_HOST_ARCH=$arch cpack -G DEB --config CPackConfig.cmake >cpack.log 2>&1) ||
	{ cat "$build/cpack.log" >&2; exit 1; }
mkdir -p out/packages
for deb in "$build"/packages/*.deb; do
	cp -f "$deb" out/packages/
	echo "out/packages/$(basename "$deb")"
done
