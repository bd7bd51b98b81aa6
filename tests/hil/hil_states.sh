#!/usr/bin/env bash
# Host-in-the-loop: the supervisor's whole state sequence driven by an operator on the evdev joystick.
#
#   bash tests/hil/hil_states.sh BUILD_DIR
#
# ema-bench-sim emulates the drivers, plant and tracker on vcan0; ema-controller runs with [joystick]
# source = "evdev" reading a FIFO into which tests/hil/joystick_player.py writes struct input_event
# records (the evdev read path without uinput). The operator: deadman down (idle -> tracking, bumpless),
# stick deflected for 1 s then centred (the reference moves, then stops), deadman up (hold), down again
# (tracking), the device goes away (end of stream: hold, not a fault); then SIGINT (shutdown: zero
# current, NMT stop, log flushed, exit 0). tests/hil/hil_states_check.py judges the capture, the log and
# the summaries. Re-runs itself through scripts/vcan-run like hil_test.sh.
set -u -o pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
root=$(cd "$here/../.." && pwd -P)
build=${1:?build dir}

if [[ ${2:-} != --inside ]]; then
	exec "$root/scripts/vcan-run" --interfaces vcan0 --timeout "${HIL_TIMEOUT:-240}" \
		-- bash "$here/hil_states.sh" "$build" --inside
fi

controller="$build/firmware/ema-controller"
bench="$build/firmware/can/ema-bench-sim"
py=/usr/bin/python3
out="$build/tests/hil/states"
mkdir -p "$out"
rm -f "$out"/*
if [[ -d /dev/shm && -w /dev/shm ]]; then work=$(mktemp -d /dev/shm/hil.XXXXXX); else work=$(mktemp -d); fi
pids=()
cleanup() {
	for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
	rm -f "$work/js.fifo"
	cp -f "$work"/* "$out"/ 2>/dev/null
	rm -rf -- "$work"
}
trap cleanup EXIT

# The HIL scenario with the operator on the FIFO: 1 axis on ABS_X, raw 0..1023 centred at 512 (a FIFO
# has no EVIOCGABS, so the calibration is configured), deadman BTN_TRIGGER (288); no run time limit.
mkfifo "$work/js.fifo"
scenario=$work/states.toml
cat >"$scenario" <<EOF
include = "$root/config/hil_feasible_eq29_1d.toml"
[can]
run_duration_s = 0
[joystick]
source = "evdev"
device = "$work/js.fifo"
deadman_code = 288
reset_code = 289
[[joystick.axes]]
code = 0
min = 0
max = 1023
center = 512
dead_zone = 0.05
EOF

candump -L -r 8388608 vcan0 >"$work/states.dump" 2>/dev/null &
dump=$!
pids+=("$dump")
sleep 0.2
"$bench" --scenario "$scenario" --truth "$work/states.truth.csv" --duration 0 >"$work/states.bench.out" 2>&1 &
b=$!
pids+=("$b")
sleep 0.3
# Player time: the controller starts once the player holds the FIFO and is idle well before the deadman
# at 1.5 s.
"$py" "$here/joystick_player.py" "$work/js.fifo" "$work/states.player.log" \
	0=ABS:0:512,KEY:288:0 \
	1.5=KEY:288:1 \
	2.0=ABS:0:768 \
	3.0=ABS:0:512 \
	3.5=KEY:288:0 \
	4.5=KEY:288:1 \
	5.0=close \
	>"$work/states.player.out" 2>&1 &
player=$!
pids+=("$player")
# The controller must open the FIFO after the player holds it open: a FIFO without a writer reads as end
# of stream, which the driver takes for an unplugged device (latched).
for _ in $(seq 100); do [[ -s $work/states.player.log ]] && break; sleep 0.05; done
"$controller" --scenario "$scenario" --log "$work/states.ctrl.csv" >"$work/states.ctrl.out" 2>&1 &
c=$!
pids+=("$c")
wait "$player"
echo "exit $?" >"$work/states.player.rc"
sleep 1.0  # held after the joystick loss
# CLOCK_REALTIME just before and just after the signal (bash builtins, no fork between them).
before=$EPOCHREALTIME
kill -INT "$c"
after=$EPOCHREALTIME
echo "${before/./} ${after/./}" >"$work/states.sigint"  # microseconds
wait "$c"
echo "exit $?" >"$work/states.ctrl.rc"
sleep 0.2
kill -INT "$b"
wait "$b"
echo "exit $?" >"$work/states.bench.rc"
kill "$dump" 2>/dev/null
wait "$dump" 2>/dev/null
pids=()
"$py" "$here/hil_states_check.py" "$work" "$scenario"
