#!/usr/bin/env bash
# Tries the controller's Debian package in a Debian rootfs of the board's architecture, run under qemu-user
# (README.md, "Try the package in an arm64 rootfs"):
#
#   sudo bash scripts/rootfs-test.sh [arm64|armhf]      (default arm64)
#
# 1. installs debootstrap, qemu-user-static and binfmt-support (apt-get), and has the kernel run the
#    target's executables through qemu (binfmt_misc);
# 2. a Debian 12 (bookworm) minbase rootfs: debootstrap --foreign from the mirror apt uses here, the second
#    stage inside the chroot under qemu; kept as build/rootfs/bookworm-ARCH.tar, so a later run only unpacks
#    it (remove the file to start from the archive again);
# 3. the package (scripts/package.sh with the cross preset) installed into a fresh copy of that rootfs with
#    apt, its dependencies from the archive;
# 4. inside the chroot: systemd-analyze verify on the installed units, ema-controller --check-config on a
#    shipped bench configuration and on the board's, ema-can-link on the board's configuration, and
#    ema-controller --check-system on the board's configuration. The chroot has no CAN interface, so the
#    pre-flight must fail, naming can0, with exit status 10 (docs/check-system.md).
#
# One line per step, `pass` or `fail`, with its seconds; a failed step prints the end of its log (all logs
# in build/rootfs/logs/). Exit status: 0 every step passed, 1 a step failed, 2 usage. The chroot's proc, sys
# and dev are unmounted on every exit; its /proc/sys and /sys are read-only, so the package's maintainer
# scripts (sysctl, udevadm trigger) cannot change the machine running the test.
set -euo pipefail
cd "$(dirname "$0")/.."

arch=${1:-arm64}
case $arch in
arm64) preset=aarch64 qemu=aarch64 ;;
armhf) preset=armhf qemu=arm ;;
*) echo "rootfs-test.sh: unknown architecture '$arch': allowed arm64, armhf" >&2; exit 2 ;;
esac
[[ $EUID -eq 0 ]] || { echo "rootfs-test.sh: must run as root (debootstrap, chroot, mount)" >&2; exit 2; }

suite=bookworm
cache=$PWD/build/rootfs
base=$cache/$suite-$arch.tar   # the rootfs after its second stage, apt's lists included
root=$cache/$suite-$arch       # this run's copy, unpacked from $base
logs=$cache/logs
mkdir -p "$cache" "$logs"
# The Debian mirror apt uses on this machine (deb822 or one-line sources), else Debian's redirector.
mirror=$(grep -rhoE 'https?://[^ ]+/debian/?( |$)' /etc/apt/sources.list /etc/apt/sources.list.d/ 2>/dev/null |
	head -n 1 | tr -d ' ' || true)
mirror=${mirror:-http://deb.debian.org/debian}

# Unmounts whatever is mounted under the rootfs, the deepest first (dev/pts before dev).
cleanup() {
	local target
	findmnt -rn -o TARGET | { grep "^$root/" || true; } | sort -r | while read -r target; do
		umount "$target" 2>/dev/null || umount -l "$target" || true
	done
	return 0
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# Refuses to delete a tree that still has something mounted under it (the host's /dev, bound in).
remove_tree() {
	if findmnt -rn -o TARGET | grep -q "^$1\(/\|$\)"; then
		echo "rootfs-test.sh: $1 still has mounts; not removing it" >&2
		return 1
	fi
	rm -rf "$1"
}

failed=0
# step NAME COMMAND...: runs COMMAND with its output in a log, prints pass or fail with the seconds taken.
step() {
	local name=$1 log start status
	shift
	log=$logs/$(tr -c 'a-z0-9\n' '-' <<<"${name,,}" | head -c 60).log
	start=$SECONDS
	# A subshell, so that set -e stops the step at its first failing command.
	set +e
	(set -e; "$@") >"$log" 2>&1
	status=$?
	set -e
	if [[ $status -eq 0 ]]; then
		printf 'pass  %-66s %5ds\n' "$name" $((SECONDS - start))
	else
		printf 'fail  %-66s %5ds  (%s)\n' "$name" $((SECONDS - start)) "${log#"$PWD"/}"
		tail -n 15 "$log" | sed 's/^/      /'
		failed=1
		return 1
	fi
}

# expect STATUS PATTERN COMMAND...: COMMAND exits with STATUS and its output has a line matching PATTERN.
expect() {
	local want=$1 pattern=$2 out status=0
	shift 2
	out=$("$@" 2>&1) || status=$?
	printf '%s\n' "$out"
	echo "exit status $status (expected $want)"
	[[ $status -eq $want ]] || return 1
	grep -qE "$pattern" <<<"$out" || { echo "no line matches: $pattern"; return 1; }
}

in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin LC_ALL=C.UTF-8 "$@"; }

tools() {
	local missing=()
	for p in debootstrap qemu-user-static binfmt-support; do
		dpkg-query -W -f '${Status}\n' "$p" 2>/dev/null | grep -q '^install ok installed$' || missing+=("$p")
	done
	[[ ${#missing[@]} -eq 0 ]] && { echo "all present"; return 0; }
	apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
}

binfmt() {
	local dir=/proc/sys/fs/binfmt_misc
	[[ -e $dir/register ]] || mount -t binfmt_misc binfmt_misc "$dir"
	[[ -e $dir/qemu-$qemu ]] || update-binfmts --enable "qemu-$qemu"
	cat "$dir/qemu-$qemu"
	grep -qx enabled "$dir/qemu-$qemu"
}

# Copies qemu into the rootfs unless the kernel holds the interpreter open itself (flag F).
qemu_in_root() {
	grep -q '^flags:.*F' "/proc/sys/fs/binfmt_misc/qemu-$qemu" ||
		install -D -m 755 "/usr/bin/qemu-$qemu-static" "$root/usr/bin/qemu-$qemu-static"
}

mount_root() {
	cp -f /etc/resolv.conf "$root/etc/resolv.conf"
	mount -t proc proc "$root/proc"
	mount --bind "$root/proc/sys" "$root/proc/sys"
	mount -o remount,bind,ro "$root/proc/sys"
	mount -t sysfs -o ro sysfs "$root/sys"
	mount --bind /dev "$root/dev"
	mount --bind /dev/pts "$root/dev/pts"
}

build_base() {
	remove_tree "$root"
	debootstrap --foreign --arch="$arch" --variant=minbase "$suite" "$root" "$mirror"
	qemu_in_root
	chroot "$root" /debootstrap/debootstrap --second-stage
	# Services are not started in a chroot (policy-rc.d, Debian policy 9.3.3).
	printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
	chmod 755 "$root/usr/sbin/policy-rc.d"
	mount_root
	in_root apt-get update
	cleanup
	tar -C "$root" -cf "$base.part" . && mv "$base.part" "$base"
}

fresh_root() {
	remove_tree "$root"
	mkdir -p "$root"
	tar -C "$root" -xf "$base"
	qemu_in_root
	mount_root
}

# Builds the packages; their paths (package.sh's output) go to $cache/packages-ARCH for the install.
package() {
	bash scripts/package.sh "$preset" | tee "$cache/packages-$arch"
}

install_package() {
	local deb
	deb=$(grep -x "out/packages/ema-controller_.*_$arch\.deb" "$cache/packages-$arch")
	cp -f "$deb" "$root/tmp/"
	in_root apt-get update
	in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "/tmp/${deb##*/}"
	in_root dpkg -s ema-controller
}

echo "rootfs test: Debian $suite $arch under qemu-$qemu, mirror $mirror"
cleanup   # a run killed before its trap left its mounts
step "tools: debootstrap, qemu-user-static, binfmt-support" tools || exit 1
step "binfmt_misc: $arch executables run through qemu-$qemu" binfmt || exit 1
if [[ -f $base ]]; then
	step "rootfs: unpack ${base#"$PWD"/}" fresh_root || exit 1
else
	step "rootfs: debootstrap $suite $arch, second stage under qemu" build_base || exit 1
	step "rootfs: a fresh copy for the package" fresh_root || exit 1
fi
step "package: scripts/package.sh $preset" package || exit 1
step "install: apt-get install ema-controller (dependencies from $suite)" install_package || exit 1

step "systemd-analyze verify ema-controller.service ema-can-link.service" \
	in_root systemd-analyze verify /lib/systemd/system/ema-controller.service \
	/lib/systemd/system/ema-can-link.service || true
step "ema-controller --check-config feasible_eq29_1d.toml (exit 0)" \
	expect 0 . in_root ema-controller --check-config /etc/ema-controller/feasible_eq29_1d.toml || true
step "ema-controller --check-config controller.toml (exit 0)" \
	expect 0 . in_root ema-controller --check-config /etc/ema-controller/controller.toml || true
step "ema-can-link controller.toml: interface=can0 (exit 0)" \
	expect 0 '^interface=can0$' in_root ema-can-link /etc/ema-controller/controller.toml || true
step "ema-controller --check-system: no can0 here, fails (exit 10)" \
	expect 10 '^fail +can interface.*can0' \
	in_root ema-controller --check-system /etc/ema-controller/controller.toml || true

cleanup
if [[ $failed -eq 0 ]]; then
	echo "rootfs test: every step passed"
else
	echo "rootfs test: a step failed"
fi
exit $failed
