#!/bin/bash
# Builds every libFuzzer target in one clang build directory and runs each one: first over its committed
# corpus (regression: every committed input runs once), then a random run from a scratch copy of it.
# docs/fuzzing.md describes the targets, their corpora and the figures of the long campaign.
#
#   scripts/fuzz.sh [SECONDS]          regression, then SECONDS (default 5) of random run per target (CI)
#   scripts/fuzz.sh --long SECONDS     the long campaign: SECONDS per target; the working corpora grow in
#                                      <build>/campaign/<target>/ and persist between campaigns
#   options: --build-dir DIR (default $EMA_FUZZ_BUILD_DIR or <repo>/build/fuzz), --only REGEX (targets
#            whose name matches), --regression-only, --jobs N (build jobs, default 2)
#
# Prints one line a target: seconds, executions, libFuzzer's cov: and ft: after the seeds and at the end,
# and the corpus size (inputs) at the start and at the end; --long prints them as a Markdown table too.
# Exit status: 0 when every target ran clean, 1 on a crash, a timeout or a sanitizer report (naming the
# target and the input: the committed file, or the crashing input written to <build>/crashes/), 2 on a
# usage error.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
build="${EMA_FUZZ_BUILD_DIR:-$repo/build/fuzz}"
seconds=5
long=0
only=""
regression_only=0
jobs=2

usage() {
  echo "usage: scripts/fuzz.sh [SECONDS] | --long SECONDS" \
       "[--build-dir DIR] [--only REGEX] [--regression-only] [--jobs N]" >&2
  exit 2
}
positive() {
  [[ "$2" =~ ^[1-9][0-9]*$ ]] || { echo "scripts/fuzz.sh: $1 must be a positive integer, got '$2'" >&2; exit 2; }
}
while [ $# -gt 0 ]; do
  case "$1" in
    --long) [ $# -ge 2 ] || usage; positive --long "$2"; seconds="$2"; long=1; shift 2 ;;
    --build-dir) [ $# -ge 2 ] || usage; build="$2"; shift 2 ;;
    --only) [ $# -ge 2 ] || usage; only="$2"; shift 2 ;;
    --regression-only) regression_only=1; shift ;;
    --jobs) [ $# -ge 2 ] || usage; positive --jobs "$2"; jobs="$2"; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "scripts/fuzz.sh: unknown option '$1'" >&2; usage ;;
    *) positive SECONDS "$1"; seconds="$1"; shift ;;
  esac
done

started=$SECONDS
mkdir -p "$build"
cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DEMA_BUILD_FUZZERS=ON -DEMA_BUILD_TESTS=OFF -DEMA_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; echo "scripts/fuzz.sh: configuring $build failed" >&2; exit 1; }
cmake --build "$build" --target ema_fuzzers -j"$jobs" >"$build/build.log" 2>&1 ||
  { tail -50 "$build/build.log"; echo "scripts/fuzz.sh: building the fuzzers failed (see $build/build.log)" >&2
    exit 1; }
echo "configure + build: $((SECONDS - started)) s"

# <build>/fuzzers.tsv (cmake/Fuzzers.cmake): name, executable, committed corpus, longest input.
mapfile -t targets < <(awk -F'\t' -v re="$only" '$1 ~ re' "$build/fuzzers.tsv")
[ ${#targets[@]} -gt 0 ] || { echo "scripts/fuzz.sh: no fuzz target matches '$only'" >&2; exit 2; }

mkdir -p "$build/crashes" "$build/logs"
status=0

# Regression: every committed input, one run each. libFuzzer prints "Running: FILE" before each one.
regress() {
  local name="$1" exe="$2" corpus="$3"
  local files=("$corpus"/*)
  [ -f "${files[0]}" ] || { echo "FAILED: $name: no committed corpus in $corpus"; return 1; }
  local log="$build/logs/$name.regression.log"
  if ! "$exe" -timeout=10 -rss_limit_mb=2048 "${files[@]}" >"$log" 2>&1; then
    echo "FAILED: $name on committed input $(grep -E '^Running: ' "$log" | tail -1 | cut -d' ' -f2-) (see $log)"
    tail -30 "$log"
    return 1
  fi
  local ran
  ran=$(grep -cE '^Executed .* in [0-9]+ ms' "$log" || true)
  if [ "$ran" -ne ${#files[@]} ]; then
    echo "FAILED: $name ran $ran of the ${#files[@]} committed inputs (see $log)"
    return 1
  fi
  echo "regression $name: ${#files[@]} committed inputs, no crash"
}

# cov: and ft: of a libFuzzer status line ("#N INITED cov: C ft: F corp: K/..."), as "C F K".
figures() { sed -nE 's/^#[0-9]+\s+\w+\s+cov: ([0-9]+) ft: ([0-9]+) corp: ([0-9]+).*/\1 \2 \3/p' | tail -1; }

table=()
fuzz_one() {
  local name="$1" exe="$2" corpus="$3" max_len="$4"
  local work="$build/work/$name"
  if [ "$long" = 1 ]; then
    work="$build/campaign/$name"
    mkdir -p "$work"
    cp -n "$corpus"/* "$work"/
  else
    rm -rf "$work"
    mkdir -p "$work"
    cp "$corpus"/* "$work"/
  fi
  local log="$build/logs/$name.log" t0=$SECONDS
  if ! "$exe" "$work" -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$build/crashes/$name-" >"$log" 2>&1; then
    local input
    input=$(grep -E 'Test unit written to' "$log" | sed 's/.*written to //' | tail -1)
    echo "FAILED: $name: crashing input ${input:-not written} (see $log)"
    tail -30 "$log"
    return 1
  fi
  local runs start_cov=0 start_ft=0 start_corp=0 cov=0 ft=0 corp=0
  runs=$(sed -nE 's/^stat::number_of_executed_units: ([0-9]+)/\1/p' "$log")
  read -r start_cov start_ft start_corp < <(grep -E '^#[0-9]+\s+INITED' "$log" | figures) || true
  read -r cov ft corp < <(grep -E '^#[0-9]+\s+(DONE|INITED|NEW|REDUCE|pulse)' "$log" | figures) || true
  local took=$((SECONDS - t0))
  printf '%-26s %4d s %10d runs  cov: %4d -> %4d  ft: %4d -> %4d  corpus: %3d -> %4d inputs\n' "$name" "$took" "$runs" \
    "$start_cov" "$cov" "$start_ft" "$ft" "$start_corp" "$corp"
  table+=("| \`$name\` | $took | $runs | $start_cov | $cov | $start_ft | $ft | $start_corp | $corp |")
}

for line in "${targets[@]}"; do
  IFS=$'\t' read -r name exe corpus max_len <<<"$line"
  regress "$name" "$exe" "$corpus" || status=1
done
echo "regression: $((SECONDS - started)) s since the start"
if [ "$regression_only" = 0 ]; then
  for line in "${targets[@]}"; do
    IFS=$'\t' read -r name exe corpus max_len <<<"$line"
    fuzz_one "$name" "$exe" "$corpus" "$max_len" || status=1
  done
fi
echo "total: $((SECONDS - started)) s"

if [ "$long" = 1 ] && [ ${#table[@]} -gt 0 ]; then
  echo
  echo "| target | seconds | executions | cov: after the seeds | cov: at the end | ft: after the seeds" \
       "| ft: at the end | corpus after the seeds | corpus at the end |"
  echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
  printf '%s\n' "${table[@]}"
fi
exit $status
