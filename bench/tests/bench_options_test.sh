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
exit $failed
