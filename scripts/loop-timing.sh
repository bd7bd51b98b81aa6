#!/bin/bash
# Wake-up latency of the fixed-rate runner next to cyclictest (Debian's rt-tests), from one run of each on
# the same machine at the same rate, policy and priority, one after the other.
#
#   scripts/loop-timing.sh [SECONDS] [PRIORITY]      (defaults 20 and 80; also LOOP_TIMING_CPU=N to pin both)
#
# Needs: cyclictest, and the privilege for SCHED_FIFO and mlockall (root, or CAP_SYS_NICE + CAP_IPC_LOCK);
# without it both tools run at the default policy and say so. Builds ema-loop-timing (Release) in
# $EMA_BUILD_DIR or <repo>/build/loop-timing unless EMA_LOOP_TIMING is set to an existing binary.
#
# Percentiles are nearest-rank over 1 us bins, each reported as the bin's upper edge (an upper bound):
# ema-loop-timing bins ((k-1) us, k us]; cyclictest truncates to whole microseconds, so its bin k holds
# [k, k+1) us and is reported here as k+1. Maxima: ours exact to 0.1 us, cyclictest's truncated to 1 us.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-20}"
prio="${2:-80}"
rate_hz=1000
cpu="${LOOP_TIMING_CPU:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

command -v cyclictest >/dev/null || { echo "loop-timing: cyclictest not found (apt-get install rt-tests)" >&2; exit 1; }
exe="${EMA_LOOP_TIMING:-}"
if [ -z "$exe" ]; then
  build="${EMA_BUILD_DIR:-$repo/build/loop-timing}"
  cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEMA_BUILD_TESTS=OFF -DEMA_BUILD_BENCHMARKS=OFF \
    >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
  cmake --build "$build" --target ema-loop-timing -j2 >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
  exe="$build/firmware/rt/ema-loop-timing"
fi

model="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
# The preemption model decides the tail: PREEMPT_RT bounds it, PREEMPT_NONE lets kernel work of any task
# delay the loop. The active one is in debugfs when mounted, else the build's default in /proc/config.gz.
preempt_model() {
  local active
  if active="$(cat /sys/kernel/debug/sched/preempt 2>/dev/null)" && [ -n "$active" ]; then
    echo "$active" | grep -oE '\([a-z]+\)' | tr -d '()'
  elif [ -r /proc/config.gz ]; then
    zcat /proc/config.gz | grep -oE '^CONFIG_PREEMPT(_RT|_NONE|_VOLUNTARY|_LAZY)?=y' | sed 's/^CONFIG_//; s/=y$//' |
      tr '\n' ' ' | sed 's/ $//'
  else
    uname -v | grep -oE 'PREEMPT[_A-Z]*' | head -1
  fi
}
virt="$(grep -qw hypervisor /proc/cpuinfo && echo "virtual machine" || echo "bare metal")"
echo "machine: nproc=$(nproc) kernel=$(uname -r) preemption=\"$(preempt_model)\" cpu=\"${model:-unknown}\" ($virt)"
echo "run: ${rate_hz} Hz, SCHED_FIFO priority ${prio}, mlockall, ${seconds} s each, one after the other, cpu=${cpu:-any}"

# Steal time (a hypervisor running other guests on our CPUs) and load, which dominate the tail on VMs.
steal_ticks() { awk '/^cpu / { print $9 + 0 }' /proc/stat; }
total_ticks() { awk '/^cpu / { t = 0; for (i = 2; i <= NF; ++i) t += $i; print t }' /proc/stat; }
steal_pct() { awk -v s0="$1" -v s1="$2" -v t0="$3" -v t1="$4" 'BEGIN { printf "%.1f", (t1 > t0) ? 100 * (s1 - s0) / (t1 - t0) : 0 }'; }

# --- ours
s0="$(steal_ticks)"; t0="$(total_ticks)"; load_before="$(cut -d' ' -f1 /proc/loadavg)"
ours_args=(--seconds "$seconds" --rate "$rate_hz" --priority "$prio")
[ -n "$cpu" ] && ours_args+=(--cpu "$cpu")
"$exe" "${ours_args[@]}" >"$work/ours.txt" 2>"$work/ours.err" || { cat "$work/ours.txt" "$work/ours.err"; exit 1; }
grep -h "warning" "$work/ours.err" | sed 's/^/  ema-loop-timing: /' || true
ours_line="$(grep '^wake_latency_us' "$work/ours.txt")"
field() { echo "$1" | tr ' ' '\n' | grep "^$2=" | cut -d= -f2; }
o50="$(field "$ours_line" p50)"; o99="$(field "$ours_line" p99)"; o999="$(field "$ours_line" p99.9)"
omax="$(field "$ours_line" max)"
ocycles="$(grep -oE '^loop: [0-9]+' "$work/ours.txt" | grep -oE '[0-9]+')"
s1="$(steal_ticks)"; t1="$(total_ticks)"

# --- cyclictest: one thread, same interval, priority, memory locking and CPU; 1 us histogram to 10 ms
ct_args=(-m -q -t 1 -p "$prio" -i "$((1000000 / rate_hz))" -D "$seconds" -h 10000 --histfile="$work/ct.hist")
[ -n "$cpu" ] && ct_args+=(-a "$cpu")
cyclictest "${ct_args[@]}" >"$work/ct.txt" 2>&1 || { cat "$work/ct.txt"; exit 1; }
s2="$(steal_ticks)"; t2="$(total_ticks)"
read -r c50 c99 c999 ccount < <(awk '
  /^[0-9]/ { bin[$1 + 0] += $2; n += $2; if ($1 + 0 > top) top = $1 + 0 }
  /Histogram Overflows/ { over = $NF + 0; n += over }
  END {
    split("0.5 0.99 0.999", q, " ")
    for (j = 1; j <= 3; ++j) {
      rank = int(q[j] * n); if (rank < q[j] * n - 1e-9) rank++; if (rank < 1) rank = 1
      cum = 0; v = "max"  # beyond the 10 ms histogram: the maximum is the only honest figure
      for (k = 0; k <= top; ++k) { cum += bin[k]; if (cum >= rank) { v = k + 1; break } }
      out = out v " "
    }
    print out n
  }' "$work/ct.hist")
cmax="$(grep -m1 'Max Latencies' "$work/ct.hist" | grep -oE '[0-9]+$' | sed 's/^0*\([0-9]\)/\1/')"
[ "$c50" = max ] && c50="$cmax"; [ "$c99" = max ] && c99="$cmax"; [ "$c999" = max ] && c999="$cmax"

printf '%-18s %8s %8s %8s %8s %9s\n' "[us]" p50 p99 p99.9 max cycles
printf '%-18s %8s %8s %8s %8s %9s\n' ema-loop-timing "$o50" "$o99" "$o999" "$omax" "$ocycles"
printf '%-18s %8s %8s %8s %8s %9s\n' cyclictest "$c50" "$c99" "$c999" "$cmax" "$ccount"
awk -v o99="$o99" -v c99="$c99" -v omax="$omax" -v cmax="$cmax" 'BEGIN {
  r99 = (c99 > 0) ? sprintf("%.2f", o99 / c99) : "n/a"; rmax = (cmax > 0) ? sprintf("%.2f", omax / cmax) : "n/a"
  printf "ratio ours/cyclictest: p99 %s, max %s\n", r99, rmax }'
grep -E "^loop:|^compute" "$work/ours.txt" | sed 's/^/ours: /'
echo "conditions: load average ${load_before} at start; CPU steal during ours $(steal_pct "$s0" "$s1" "$t0" "$t1")%," \
  "during cyclictest $(steal_pct "$s1" "$s2" "$t1" "$t2")%"
