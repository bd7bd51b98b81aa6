#!/usr/bin/env bash
# ema-bench-sim refuses malformed fault options before it opens anything: exit status 2 and a message
# naming the option, the value and the form it expects.
#   bash bench_options_test.sh BENCH_EXE SCENARIO [EMULATOR [ARG...]]
# EMULATOR: what runs a cross-built bench on this machine (qemu-user); none on the host.
set -u
bench=("${@:3}" "${1:?bench executable}")
scenario=${2:?scenario}
failed=0
# expect OPTION VALUE FORM: the bench must fail on "OPTION VALUE" with a message holding all three.
expect() {
	local out rc
	out=$("${bench[@]}" --scenario "$scenario" --duration 0.01 "$1" "$2" 2>&1 >/dev/null)
	rc=$?
	if [[ $rc -ne 2 || $out != *"$1 $2"* || $out != *"$3"* ]]; then
		echo "FAIL: $1 $2: exit $rc, message: ${out%%$'\n'*}"
		failed=1
	else
		echo "ok: $1 $2: ${out%%$'\n'*}"
	fi
}
expect --position-offset abc "T:DX"
expect --position-offset 2.0 "T:DX"
expect --position-offset 2.0:0 "T:DX"          # a zero shift injects nothing
expect --position-offset -1:0.2 "T:DX"         # a time before the start
expect --position-offset 2.0:11 "T:DX"         # beyond any workspace this configuration accepts
expect --position-nan later "expected T"
expect --position-nan -3 "expected T"
expect --tx-corrupt-burst 2.0 "T:D"
expect --tx-corrupt-burst 2.0:0 "T:D"          # an empty burst injects nothing
expect --tx-corrupt-burst 2.0:-0.5 "T:D"
expect --heartbeat-stop 1.5:2 "NODE:T"         # a node ID is a whole number
expect --bus-off x:0.5 "T:D"
expect --babble 3.0 "T:D"
expect --babble 3.0:0 "T:D"                  # an empty babble injects nothing
# The tracker's clock: each field refused by name with its range.
expect --tracker-clock 0.5 "OFFSET_S:DRIFT_PPM[:STEP_AT_S:STEP_S] (2 or 4 fields, 1 given)"
expect --tracker-clock x:100 "OFFSET_S 'x' is not seconds in [-1e+06, 1e+06]"
expect --tracker-clock 0.5:150 "DRIFT_PPM '150' is not ppm in [-100, 100]"
expect --tracker-clock 0.5:100:-2:0.02 "STEP_AT_S '-2' is not seconds after the bench started"
expect --tracker-clock 0.5:100:4:0 "STEP_S '0' is not seconds in [-10, 10], non-zero"
# A schedule file (bench/fault_schedule.hpp): each bad line refused with the file, its line and the field.
sched=$(mktemp -d)
trap 'rm -rf -- "$sched"' EXIT
schedule() { printf '# a comment\n1.0 0.2 rx-corrupt\n%s\n' "$2" >"$sched/$1"; echo "$sched/$1"; }
expect --schedule "$(schedule kind '2.0 0.3 heartbeat-stpo 1')" ":3: unknown fault 'heartbeat-stpo'"
expect --schedule "$(schedule node '2.0 0.3 heartbeat-stop 1.5')" ":3: NODE 1.5: expected a whole number in [1, 127]"
expect --schedule "$(schedule span '2.0 0 position-nan')" ":3: D 0: expected a number"
expect --schedule "$(schedule time '-1 0.3 position-nan')" ":3: T -1: expected a number in [0, 1e+06]"
expect --schedule "$(schedule extra '2.0 0.3 position-stop 7')" ":3: '7' after the fault"
expect --schedule "$(schedule dx '2.0 0.3 position-offset')" ":3: missing DX"
expect --schedule "$sched/none" "cannot be read"
exit $failed
