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
# current, NMT stop, log flushed, exit 0). A second run faults (the bench falls silent) and checks the
# operator reset: refused with the deadman held, accepted released, the drivers restarted, armed again.
# tests/hil/hil_states_check.py judges the captures, the logs and the summaries. Re-runs itself through
# scripts/vcan-run like hil_test.sh.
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
# has no EVIOCGABS, so the calibration is configured), deadman BTN_TRIGGER (288), reset BTN_THUMB (289);
# no run time limit: the operator ends the run with SIGINT. The drivers' setpoint watchdog is 40 cycles
# (200 ms) instead of the HIL file's 10, and the heartbeat timeout 5 periods (500 ms) instead of 3: these
# runs are about the operator's states over 9 s each, and a process descheduled for 100-300 ms by a
# loaded host (seen in User-Mode Linux) would otherwise trip them; hil.kill, hil.heartbeat and
# hil.bench_faults test those limits themselves.
mkfifo "$work/js.fifo"
scenario=$work/states.toml
cat >"$scenario" <<EOF
include = "$root/config/hil_feasible_eq29_1d.toml"
[can]
run_duration_s = 0
watchdog_cycles = 40
heartbeat_timeout_factor = 5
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

# run_operator NAME "BENCH OPTIONS" STEP...: candump; the player (joystick_player.py STEPs, the last of
# which signals the controller), which holds the FIFO open and waits; the bench; the controller, whose
# start is the player's time 0 (so the operator's steps and the bench's fault times, bench time = player
# time + about 0.3 s, land where the script says whatever the start-up delays). Waits for the
# controller, then stops the bench (SIGINT: it prints its counters) and candump.
run_operator() {
	local name=$1 bench_opts=$2
	shift 2
	candump -L -r 8388608 vcan0 >"$work/$name.dump" 2>/dev/null &
	local dump=$!
	pids+=("$dump")
	"$py" "$here/joystick_player.py" "$work/js.fifo" "$work/$name.player.log" --wait-for "$work/$name.ctrl.pid" \
		"$@" >"$work/$name.player.out" 2>&1 &
	local player=$!
	pids+=("$player")
	# The controller must open the FIFO after the player holds it open: a FIFO without a writer reads as
	# end of stream, which the driver takes for an unplugged device (latched).
	for _ in $(seq 200); do [[ -s $work/$name.player.log ]] && break; sleep 0.05; done
	# shellcheck disable=SC2086
	"$bench" --scenario "$scenario" --truth "$work/$name.truth.csv" --duration 0 $bench_opts \
		>"$work/$name.bench.out" 2>&1 &
	local b=$!
	pids+=("$b")
	sleep 0.3
	"$controller" --scenario "$scenario" --log "$work/$name.ctrl.csv" >"$work/$name.ctrl.out" 2>&1 &
	local c=$!
	pids+=("$c")
	echo "$c" >"$work/$name.ctrl.pid.tmp" && mv "$work/$name.ctrl.pid.tmp" "$work/$name.ctrl.pid"
	wait "$c"
	echo "exit $?" >"$work/$name.ctrl.rc"
	wait "$player"
	echo "exit $?" >"$work/$name.player.rc"
	sleep 0.2
	kill -INT "$b"
	wait "$b"
	echo "exit $?" >"$work/$name.bench.rc"
	kill "$dump" 2>/dev/null
	wait "$dump" 2>/dev/null
	pids=()
}

status=0
# 1. The sequence (player time = the controller's; it is idle well before 1.5 s): arm, stick 1 s,
#    centre, release (hold), arm again, device gone (hold), SIGINT.
run_operator states "" \
	0=ABS:0:512,KEY:288:0 \
	1.5=KEY:288:1 \
	2.0=ABS:0:768 \
	3.0=ABS:0:512 \
	3.5=KEY:288:0 \
	4.5=KEY:288:1 \
	5.0=close \
	6.0=sigint:"$work/states.ctrl.pid"
"$py" "$here/hil_states_check.py" sequence "$work" "$scenario" || status=1

# 2. Fault and operator reset: the bench falls silent for 0.8 s from its 4.0 s (about 3.7 s player time),
#    so the drivers' heartbeats are lost: fault. A reset with the deadman held is refused; with it
#    released the reset restarts the drivers (NMT reset) and the operator arms again.
run_operator reset "--bus-off 4.0:0.8" \
	0=ABS:0:512,KEY:288:0 \
	1.5=KEY:288:1 \
	5.0=KEY:289:1 \
	5.1=KEY:289:0 \
	5.5=KEY:288:0 \
	6.0=KEY:289:1 \
	6.1=KEY:289:0 \
	7.5=KEY:288:1 \
	8.5=sigint:"$work/reset.ctrl.pid"
"$py" "$here/hil_states_check.py" reset "$work" "$scenario" || status=1
exit $status
