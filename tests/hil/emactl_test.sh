#!/usr/bin/env bash
# Bench commissioning over vcan0: emactl against ema-bench-sim emulating benches that differ from their
# configuration (config/hil_commissioning_3d.toml; the truths in tests/hil/emactl/*.toml). One vcan-run
# (one User-Mode Linux boot) runs every case; tests/hil/emactl_check.py judges them.
#
#   bash tests/hil/emactl_test.sh BUILD_DIR
#
# Cases (outputs WORK/CASE.{json,rc,dump,bench.out}, copied to BUILD_DIR/tests/hil/emactl/):
#   scan_faults     node 4 absent, two nodes answer with ID 2: scan names both, lists exactly the others
#   scan_ok         the bench as configured: scan passes
#   wiring_faults   coils 0 and 1 swapped, 3 inverted, 5 dead: wiring-check names each
#   wiring_ok       the bench as configured (5 Hz current loops, heating): wiring-check passes
#   sigint          SIGINT in the middle of a coil-test: zero setpoints within 2 cycles, then NMT stop;
#                   monitor --once beside it (monitor.json)
#   sigterm         SIGTERM in the middle of a coil-test: the same as SIGINT
#   coil_limit      coils whose own current_limit_a (0.3 A) is below the commissioning limit (0.5 A): a
#                   coil-test asked for 0.5 A commands at most 0.3 A in every frame
#   no_arm          coil-test without --arm: refused (exit 2), no setpoint on the bus
#   other_controller  a second controller's heartbeat on the bus: coil-test --arm refused (exit 5), no setpoint
#   calibrate       still phantom, true matrix 10 % off the configured one: recovered within its noise
#   rank_deficient  true matrix of rank 2: refused (exit 1), no snippet
set -u -o pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
root=$(cd "$here/../.." && pwd -P)
build=${1:?build dir}

if [[ ${2:-} != --inside ]]; then
	"$root/scripts/vcan-run" --interfaces vcan0 --timeout "${HIL_TIMEOUT:-500}" \
		-- bash "$here/emactl_test.sh" "$build" --inside || exit $?
	exec /usr/bin/python3 "$here/emactl_check.py" "$build/tests/hil/emactl" "$root/config/hil_commissioning_3d.toml"
fi

emactl="$build/tools/emactl/emactl"
bench="$build/bench/ema-bench-sim"
cfg="$root/config/hil_commissioning_3d.toml"
truths="$here/emactl"
out="$build/tests/hil/emactl"
mkdir -p "$out"
rm -f "$out"/*
if [[ -d /dev/shm && -w /dev/shm ]]; then work=$(mktemp -d /dev/shm/emactl.XXXXXX); else work=$(mktemp -d); fi
pids=()
cleanup() {
	for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
	cp -f "$work"/* "$out"/ 2>/dev/null
	rm -rf -- "$work"
}
trap cleanup EXIT

# start NAME TRUTH: candump and the bench (truth file TRUTH, or none), the nodes up before emactl runs.
start() {
	local name=$1 truth=$2
	candump -L vcan0 > "$work/$name.dump" &
	dump_pid=$!
	local opt=()
	[[ $truth != none ]] && opt=(--bench-truth "$truths/$truth.toml")
	"$bench" --scenario "$cfg" "${opt[@]}" > "$work/$name.bench.out" 2>&1 &
	bench_pid=$!
	pids=("$dump_pid" "$bench_pid")
	sleep 0.5
}
# finish: stops the bench (SIGINT: it prints its counters) and candump.
finish() {
	kill -INT "$bench_pid"; wait "$bench_pid"
	sleep 0.1
	kill "$dump_pid"; wait "$dump_pid" 2>/dev/null
	pids=()
	cp -f "$work"/* "$out"/ 2>/dev/null  # case by case: a run cut short by the timeout keeps what it did
}
# run NAME ARGS...: emactl --config CFG --json ARGS, its stdout in NAME.json, stderr in NAME.err, status in NAME.rc.
run() {
	local name=$1
	shift
	# A command that hangs fails its own case (status 124) instead of the whole run's timeout.
	timeout -s INT 150 "$emactl" --config "$cfg" --json "$@" > "$work/$name.json" 2> "$work/$name.err"
	echo $? > "$work/$name.rc"
}

start scan_faults scan_faults; run scan_faults scan; finish
start scan_ok none; run scan_ok scan; finish
start wiring_faults wiring_faults; run wiring_faults wiring-check --arm --duration 0.5; finish
# A 0.5 A test current stepped by 0.25 A: 25 status counts, so that the rise time is resolved (check).
start wiring_ok correct; run wiring_ok wiring-check --arm --current 0.5 --step 0.25 --duration 0.5; finish

start sigint correct
"$emactl" --config "$cfg" --json coil-test 2 --current 0.4 --duration 10 --arm > "$work/sigint.json" 2> "$work/sigint.err" &
emactl_pid=$!
# monitor beside it: a decoded view of the bus emactl drives (it never sends itself).
sleep 1.0
"$emactl" --config "$cfg" --json monitor --once --refresh 0.5 > "$work/monitor.json" 2> "$work/monitor.err"
echo $? > "$work/monitor.rc"
sleep 1.0
# The instants before and after the kill on CLOCK_REALTIME (candump's clock), without a fork between
# them and it. The judge counts from the second: the signal is pending by then (emactl may have run
# between the two while this shell was descheduled, and then sent only what it sent before seeing it).
t_before=$EPOCHREALTIME
kill -INT "$emactl_pid"
t_after=$EPOCHREALTIME
echo "$t_before $t_after" > "$work/sigint.t"
wait "$emactl_pid"; echo $? > "$work/sigint.rc"
finish

start sigterm correct
"$emactl" --config "$cfg" --json coil-test 2 --current 0.4 --duration 10 --arm > "$work/sigterm.json" 2> "$work/sigterm.err" &
emactl_pid=$!
sleep 2.0
t_before=$EPOCHREALTIME
kill -TERM "$emactl_pid"
t_after=$EPOCHREALTIME
echo "$t_before $t_after" > "$work/sigterm.t"
wait "$emactl_pid"; echo $? > "$work/sigterm.rc"
finish

# The bench as configured; emactl reads the same configuration with every coil limited to 0.3 A (and the
# operator's speed limit lowered to what such coils can reach, which the configuration checks).
low="$work/coil_limit.toml"
printf 'include = "%s"\n[coils]\ncurrent_limit_a = [0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3]\n[limits]\nmax_speed_mps = 0.001\n' \
	"$cfg" > "$low"
start coil_limit correct
timeout -s INT 150 "$emactl" --config "$low" --json coil-test 2 --current 0.5 --duration 0.5 --arm \
	> "$work/coil_limit.json" 2> "$work/coil_limit.err"
echo $? > "$work/coil_limit.rc"
finish

start no_arm correct; run no_arm coil-test 0 --current 0.2; finish

start other_controller correct
# Another controller's heartbeat every 50 ms from one process (0x77F: node 0x7F operational; the CRC is
# not needed: emactl refuses any frame on that identifier).
cangen vcan0 -I 77F -L 5 -D 0500000000 -g 50 &
other_pid=$!
sleep 0.3
run other_controller coil-test 0 --current 0.2 --arm
kill "$other_pid"; wait "$other_pid" 2>/dev/null
finish

start calibrate calibrate; run calibrate calibrate --arm --output "$work/calibrate.snippet.toml"; finish
start rank_deficient rank_deficient; run rank_deficient calibrate --arm --output "$work/rank_deficient.snippet.toml"; finish
exit 0
