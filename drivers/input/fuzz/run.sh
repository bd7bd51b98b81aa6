#!/bin/bash
# Builds the evdev event-decoder fuzzer with clang in its own build directory and runs it briefly.
#
#   drivers/input/fuzz/run.sh [SECONDS]     (default 20; also FUZZ_SECONDS)
#
# Build directory: $EMA_INPUT_FUZZ_BUILD_DIR or <repo>/build/fuzz-input. The corpus persists in
# <build>/corpus/fuzz_input_events, crashes go to <build>/crashes/. Exit status is non-zero on a crash.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../../.." && pwd)"
build="${EMA_INPUT_FUZZ_BUILD_DIR:-$repo/build/fuzz-input}"
seconds="${1:-${FUZZ_SECONDS:-20}}"
jobs="${FUZZ_BUILD_JOBS:-2}"
name=fuzz_input_events

mkdir -p "$build"
cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DEMA_BUILD_FUZZERS=ON -DEMA_BUILD_TESTS=OFF -DEMA_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target "$name" -j"$jobs"

exe="$build/drivers/input/fuzz/$name"
corpus="$build/corpus/$name"
mkdir -p "$corpus" "$build/crashes"
echo "== $name (${seconds}s)"
# 40 input_event records (24 bytes each on 64-bit) after the 36-byte calibration header.
if ! "$exe" "$corpus" -max_total_time="$seconds" -max_len=1024 -print_final_stats=1 \
    -artifact_prefix="$build/crashes/$name-" >"$build/$name.log" 2>&1; then
  echo "FAILED: $name (see $build/$name.log)"
  tail -30 "$build/$name.log"
  exit 1
fi
grep -E "^stat::number_of_executed_units|^Done" "$build/$name.log" | tr '\n' ' '
echo
