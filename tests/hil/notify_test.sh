#!/usr/bin/env bash
# The systemd notification protocol of ema-controller over vcan0 with the emulated bench
# (tests/hil/notify_test.py says what it checks).
#
#   bash tests/hil/notify_test.sh BUILD_DIR
#
# Re-runs itself through scripts/vcan-run. Outputs (the messages received, the programs' output) are
# copied to BUILD_DIR/tests/hil/notify/. Exit status: the test's (0 pass).
set -u -o pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
root=$(cd "$here/../.." && pwd -P)
build=${1:?build dir}
if [[ ${2:-} != --inside ]]; then
	exec "$root/scripts/vcan-run" --interfaces vcan0 --timeout "${HIL_TIMEOUT:-240}" \
		-- bash "$here/notify_test.sh" "$build" --inside
fi
out="$build/tests/hil/notify"
mkdir -p "$out"
rm -f "$out"/*
if [[ -d /dev/shm && -w /dev/shm ]]; then work=$(mktemp -d /dev/shm/hil.XXXXXX); else work=$(mktemp -d); fi
trap 'rm -f "$work/notify.sock"; cp -f "$work"/* "$out"/ 2>/dev/null; rm -rf -- "$work"' EXIT
# The HIL bench; the drivers may take as long as the test needs to start them, the operator never holds
# the deadman (nothing is energized), no run time limit (the test ends the run with SIGINT), and the
# patient heartbeat timeout and setpoint watchdog of hil.states (tests/hil/hil_test.sh): a bench started
# on a loaded host stalls at first. The faults the stopped loop causes (the drivers' watchdogs) are the
# drivers doing their job; this test judges only the notifications.
cat >"$work/notify.toml" <<EOT
include = "$root/config/hil_feasible_eq29_1d.toml"
[can]
driver_wait_s = 30
run_duration_s = 0
heartbeat_timeout_factor = 5
watchdog_cycles = 40
[sim.joystick]
script = [[0.0, 0, 0.0]]
EOT
/usr/bin/python3 "$here/notify_test.py" "$build/firmware/ema-controller" "$build/bench/ema-bench-sim" \
	"$work/notify.toml" "$work"
