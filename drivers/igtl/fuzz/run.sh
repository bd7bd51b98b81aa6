#!/bin/bash
# Builds the OpenIGTLink decoder fuzzer with clang in its own build directory and runs it, seeded with
# the committed corpus of valid messages (drivers/igtl/fuzz/corpus/: TRANSFORM, POSITION, TDATA, each
# prefixed by the byte that selects the configured type).
#
#   drivers/igtl/fuzz/run.sh [SECONDS]     (default 20; also FUZZ_SECONDS)
#
# Build directory: $EMA_IGTL_FUZZ_BUILD_DIR or <repo>/build/fuzz-igtl. The working corpus starts as a copy
# of the committed one and persists in <build>/corpus; crashes go to <build>/crashes/. Prints libFuzzer's
# final coverage (cov:) and exits non-zero on a crash.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../../.." && pwd)"
build="${EMA_IGTL_FUZZ_BUILD_DIR:-$repo/build/fuzz-igtl}"
seconds="${1:-${FUZZ_SECONDS:-20}}"
jobs="${FUZZ_BUILD_JOBS:-2}"
name=fuzz_igtl_decoder

mkdir -p "$build"
cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DEMA_BUILD_FUZZERS=ON -DEMA_BUILD_TESTS=OFF -DEMA_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target "$name" -j"$jobs"

exe="$build/drivers/igtl/fuzz/$name"
corpus="$build/corpus"
mkdir -p "$corpus" "$build/crashes"
cp -n "$repo"/drivers/igtl/fuzz/corpus/* "$corpus"/
echo "== $name (${seconds}s, seeded with $(ls "$repo"/drivers/igtl/fuzz/corpus | wc -l) committed messages)"
# A TDATA of 4 elements is 58 + 280 bytes; 1024 leaves room for larger ones.
if ! "$exe" "$corpus" -max_total_time="$seconds" -max_len=1024 -print_final_stats=1 \
    -artifact_prefix="$build/crashes/$name-" >"$build/$name.log" 2>&1; then
  echo "FAILED: $name (see $build/$name.log)"
  tail -30 "$build/$name.log"
  exit 1
fi
grep -E "^#[0-9]+.*(DONE|pulse)" "$build/$name.log" | tail -1
grep -E "^stat::number_of_executed_units|^Done" "$build/$name.log" | tr '\n' ' '
echo
