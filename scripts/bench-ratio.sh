#!/bin/bash
# The control-step, estimator and simulation-speed benchmarks of this build side by side with a
# reference build, as ratios: on a shared or noisy machine only a ratio of runs taken at the same time means anything.
#
#   scripts/bench-ratio.sh REF [REPS]     (REPS defaults to 5)
#
# REF is a commit (built once into build/ref-<commit>, release preset flags, the two benchmark targets
# only) or the directory of an existing release build. This build is build/release (or $EMA_BUILD_DIR),
# built first if missing. Each repetition runs the reference, then this build, of each benchmark, so
# both see the same load; the figures are medians over the repetitions, each benchmark's ratio the
# median of the per-repetition ratios (this build / reference: below 1 is faster for a time, above 1 is
# faster for a rate).
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
ref="${1:?usage: scripts/bench-ratio.sh REF_COMMIT_OR_BUILD_DIR [REPS]}"
reps="${2:-5}"
build="${EMA_BUILD_DIR:-$repo/build/release}"
targets=(ema_benchmark_control ema_benchmark_estimator ema_benchmark_sim)
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

if [ -d "$ref" ]; then
  ref_build="$(cd "$ref" && pwd)"
else
  commit="$(git -C "$repo" rev-parse --short "$ref^{commit}")"
  src="$repo/build/ref-$commit"
  ref_build="$src/build/release"
  if [ ! -x "$ref_build/firmware/benchmarks/ema_benchmark_sim" ] || [ ! -x "$ref_build/control/benchmarks/ema_benchmark_control" ]; then
    mkdir -p "$src"
    git -C "$repo" archive "$commit" | tar -x -C "$src"
    # An archive is no git checkout: the package maintainer cannot come from the committer.
    (cd "$src" && cmake --preset release -DEMA_PACKAGE_MAINTAINER="reference build <ref@localhost>") \
      >"$work/ref-configure.log" 2>&1 || { cat "$work/ref-configure.log"; exit 1; }
    (cd "$src" && cmake --build --preset release -j2 --target "${targets[@]}") >"$work/ref-build.log" 2>&1 ||
      { cat "$work/ref-build.log"; exit 1; }
  fi
fi
if [ ! -x "$build/firmware/benchmarks/ema_benchmark_sim" ] || [ ! -x "$build/control/estimation/benchmarks/ema_benchmark_estimator" ] ||
   [ ! -x "$build/control/benchmarks/ema_benchmark_control" ]; then
  (cd "$repo" && cmake --preset release >"$work/configure.log" 2>&1 && cmake --build --preset release -j2 --target "${targets[@]}" \
    >"$work/build.log" 2>&1) || { cat "$work/configure.log" "$work/build.log" 2>/dev/null; exit 1; }
fi

run() {  # run BUILD_DIR NAME REP
  local dir="$1" name="$2" rep="$3"
  "$dir/control/benchmarks/ema_benchmark_control" --benchmark_min_time=1 --benchmark_format=json \
    >"$work/$name-ctl-$rep.json" 2>/dev/null
  "$dir/control/estimation/benchmarks/ema_benchmark_estimator" --benchmark_min_time=1 --benchmark_format=json \
    >"$work/$name-est-$rep.json" 2>/dev/null
  "$dir/firmware/benchmarks/ema_benchmark_sim" --benchmark_min_time=2 --benchmark_format=json \
    >"$work/$name-sim-$rep.json" 2>/dev/null
}
for ((r = 1; r <= reps; r++)); do
  run "$ref_build" ref "$r"
  run "$build" new "$r"
  echo "repetition $r of $reps done" >&2
done

echo "reference: $ref ($ref_build); this build: $build; $reps repetitions, alternating; load average $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$work" "$reps" <<'EOF'
import json, statistics, sys
work, reps = sys.argv[1], int(sys.argv[2])
def load(name, kind, rep):
    with open(f"{work}/{name}-{kind}-{rep}.json") as f:
        return {b["name"]: b for b in json.load(f)["benchmarks"]}
rows = []
for kind, key, unit in (("ctl", "cpu_time", "ns per step (CPU)"), ("est", "cpu_time", "ns per cycle (CPU)"), ("sim", "sim_s_per_wall_s", "simulated s per CPU s")):
    names = list(load("ref", kind, 1))
    for n in names:
        ref = [load("ref", kind, r)[n][key] for r in range(1, reps + 1)]
        new = [load("new", kind, r)[n][key] for r in range(1, reps + 1)]
        ratio = statistics.median(b / a for a, b in zip(ref, new))
        allocs = [load(w, kind, r)[n].get("allocations") for w in ("ref", "new") for r in range(1, reps + 1)]
        note = f", allocations {max(allocs):.0f}" if None not in allocs else ""
        rows.append((n, unit + note, statistics.median(ref), statistics.median(new), ratio))
w = max(len(r[0]) for r in rows)
print(f"{'benchmark':<{w}}  {'reference':>10}  {'this build':>10}  {'ratio':>6}  unit")
for n, unit, a, b, q in rows:
    print(f"{n:<{w}}  {a:>10.1f}  {b:>10.1f}  {q:>6.3f}  {unit}")
EOF
