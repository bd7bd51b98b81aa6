#!/bin/bash
# Builds the telemetry datagram fuzzer with clang in its own build directory and runs it from the committed
# seed corpus (drivers/telemetry/fuzz/corpus/, valid datagrams), printing libFuzzer's final coverage.
#
#   drivers/telemetry/fuzz/run.sh [SECONDS]     (default 20; also FUZZ_SECONDS)
#
# Build directory: $EMA_TELEMETRY_FUZZ_BUILD_DIR or <repo>/build/fuzz-telemetry. The working corpus grows
# in <build>/corpus/, crashes go to <build>/crashes/. Exit status is non-zero on a crash.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../../.." && pwd)"
build="${EMA_TELEMETRY_FUZZ_BUILD_DIR:-$repo/build/fuzz-telemetry}"
seconds="${1:-${FUZZ_SECONDS:-20}}"
jobs="${FUZZ_BUILD_JOBS:-2}"
name=fuzz_telemetry_datagram

mkdir -p "$build"
cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DEMA_BUILD_FUZZERS=ON -DEMA_BUILD_TESTS=OFF -DEMA_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target "$name" -j"$jobs"

exe="$build/drivers/telemetry/fuzz/$name"
corpus="$build/corpus/$name"
mkdir -p "$corpus" "$build/crashes"
echo "== $name (${seconds}s, seeded from drivers/telemetry/fuzz/corpus)"
if ! "$exe" "$corpus" "$repo/drivers/telemetry/fuzz/corpus" -max_total_time="$seconds" -max_len=1024 \
    -print_final_stats=1 -artifact_prefix="$build/crashes/$name-" >"$build/$name.log" 2>&1; then
  echo "FAILED: $name (see $build/$name.log)"
  tail -30 "$build/$name.log"
  exit 1
fi
grep -E "INITED|DONE" "$build/$name.log" | sed -E 's/^#([0-9]+)\s+(\w+)\s+(cov: [0-9]+ ft: [0-9]+).*/\2 after \1 runs: \3/'
grep -E "^stat::number_of_executed_units" "$build/$name.log"
