#!/usr/bin/env bash
# Quick start (2): installs what is missing, builds everything and runs every test: unit, closed-loop,
# configuration, CAN protocol and DBC cross-check, host-in-the-loop over a real vcan (natively, or inside
# User-Mode Linux where the kernel has no CAN), and every fuzzer over its committed corpus and briefly at
# random (scripts/fuzz.sh). Then the in-process suite
# under AddressSanitizer + UndefinedBehaviorSanitizer and the threaded parts under ThreadSanitizer
# (scripts/sanitize.sh). Then the 32-bit board
# build (armhf), whose unit, closed-loop and configuration tests run under qemu-user; the 64-bit one is
# `bash scripts/cross-test.sh aarch64`, left out here for CI's time (README.md, Cross builds).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset dev >/dev/null
cmake --build --preset dev -j"$(nproc)"
# A test that fails is run once more (and reported failed only if it fails again): the host-in-the-loop
# cases judge real processes' timing inside User-Mode Linux on a shared 2-core machine, where a stall of
# the host now and then moves one of their instants past its bound (hil.flood, once in three CI runs of
# the same commit); the log keeps the failed attempt. A deterministic failure fails both times.
ctest --preset dev --repeat until-pass:2
bash scripts/sanitize.sh
bash scripts/cross-test.sh armhf
