#!/bin/bash
# Builds the coil-protocol fuzzers with clang in their own build directory and runs each one briefly.
#
#   drivers/fuzz/run_fuzzers.sh [SECONDS_PER_TARGET]     (default 20; also FUZZ_SECONDS)
#
# Build directory: $EMA_FUZZ_BUILD_DIR or <repo>/build/fuzz. Corpora persist in <build>/corpus/<target>,
# crashes are written to <build>/crashes/. Exit status is non-zero when a target finds a crash.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
build="${EMA_FUZZ_BUILD_DIR:-$repo/build/fuzz}"
seconds="${1:-${FUZZ_SECONDS:-20}}"
jobs="${FUZZ_BUILD_JOBS:-2}"

cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DEMA_BUILD_FUZZERS=ON -DEMA_BUILD_TESTS=OFF -DEMA_BUILD_BENCHMARKS=OFF >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
cmake --build "$build" --target ema_can_fuzzers -j"$jobs"

mkdir -p "$build/crashes"
status=0
for exe in "$build"/drivers/fuzz/fuzz_can_*; do
  [ -x "$exe" ] || continue
  name="$(basename "$exe")"
  corpus="$build/corpus/$name"
  mkdir -p "$corpus"
  # The position datagram's committed seeds (make_position_corpus.py): valid version-1 and -2 datagrams.
  [ "$name" = fuzz_can_position_datagram ] && cp -n "$repo"/drivers/fuzz/position_corpus/* "$corpus"/
  echo "== $name (${seconds}s)"
  if ! "$exe" "$corpus" -max_total_time="$seconds" -max_len=128 -print_final_stats=1 \
      -artifact_prefix="$build/crashes/$name-" >"$build/$name.log" 2>&1; then
    echo "FAILED: $name (see $build/$name.log)"
    tail -30 "$build/$name.log"
    status=1
  else
    { grep -E "^#[0-9]+.*(DONE|pulse)" "$build/$name.log" | tail -1 | grep -oE "cov: [0-9]+ ft: [0-9]+" | tr '\n' ' ' || true
      grep -E "^stat::number_of_executed_units|^Done" "$build/$name.log" | tr '\n' ' '; }
    echo
  fi
done
exit $status
