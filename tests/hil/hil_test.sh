#!/usr/bin/env bash
# Host-in-the-loop tests: ema-controller and ema-bench-sim as separate processes over vcan0.
#
#   bash tests/hil/hil_test.sh CASE BUILD_DIR
#   CASE: tracking | dbc | kill | heartbeat | faults | bench_faults | supervisor_faults | bad_input | states
#         | restart | foreign_sender | igtl | tracker_clock | flood | chaos | chaos-long [SEED]
#
# Re-runs itself through scripts/vcan-run (native vcan, or User-Mode Linux where the kernel has no CAN), so
# both processes and candump share one vcan0. Outputs are written to a tmpfs while running (hostfs writes
# are slow inside UML) and copied to BUILD_DIR/tests/hil/CASE/ for inspection; tests/hil/hil_check.py
# judges them (tests/hil/hil_states_check.py the states case; the judgements are in tests/hil/hilcheck/),
# with the fault bits the build wrote from the firmware (BUILD_DIR/tests/hil/fault_bits.json, target
# ema_hil_fault_bits). Exit status: the test's own (0 pass).
set -u -o pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
root=$(cd "$here/../.." && pwd -P)
case_name=${1:?case}
build=${2:?build dir}

# chaos-long: 10 minutes of closed loop (docs/hil.md, hil.chaos); its optional seed follows the build dir.
# Its judge reads 10^5 cycles and 10^6 bench ticks: it runs here, on the outputs copied out of the guest,
# not inside User-Mode Linux, whose time limit it would otherwise share.
chaos_seed=${CHAOS_SEED:-1}
if [[ $case_name == chaos-long && ${3:-} != --inside ]]; then
	[[ -n ${3:-} ]] && chaos_seed=$3
	"$root/scripts/vcan-run" --interfaces vcan0 --timeout "${HIL_TIMEOUT:-900}" \
		-- env CHAOS_SEED="$chaos_seed" bash "$here/hil_test.sh" "$case_name" "$build" --inside
	rc=$?
	[[ $rc -ne 0 ]] && exit "$rc"
	out="$build/tests/hil/$case_name"
	HIL_FAULT_BITS="$build/tests/hil/fault_bits.json" exec /usr/bin/python3 "$here/hil_chaos_check.py" "$out" \
		"$out/chaos.toml" "$out/chaos.plan.json"
fi
if [[ ${3:-} != --inside ]]; then
	exec "$root/scripts/vcan-run" --interfaces vcan0 --timeout "${HIL_TIMEOUT:-240}" \
		-- env CHAOS_SEED="$chaos_seed" bash "$here/hil_test.sh" "$case_name" "$build" --inside
fi

controller="$build/firmware/ema-controller"
bench="$build/bench/ema-bench-sim"
scenario="$root/config/hil_feasible_eq29_1d.toml"
py=/usr/bin/python3
check=("$py" "$here/hil_check.py")
export HIL_FAULT_BITS="$build/tests/hil/fault_bits.json"
out="$build/tests/hil/$case_name"
mkdir -p "$out"
rm -f "$out"/*
if [[ -d /dev/shm && -w /dev/shm ]]; then work=$(mktemp -d /dev/shm/hil.XXXXXX); else work=$(mktemp -d); fi
pids=()
cleanup() {
	for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
	find "$work" -maxdepth 1 -type p -delete  # a FIFO would block cp
	cp -f "$work"/* "$out"/ 2>/dev/null
	rm -rf -- "$work"
}
trap cleanup EXIT

# run_pair NAME [--kill-at S] [--down-at S] [--scenario FILE] [--operator FIFO] [--rss] -- [bench options]:
# candump, the bench, then the controller (the bench's nodes must be up when the controller sends NMT
# start), both on FILE (default the HIL scenario). Waits for the controller, then stops the bench (SIGINT:
# it prints its counters) and candump. Outputs: WORK/NAME.{dump,ctrl.csv,ctrl.out,ctrl.rc,truth.csv,
# bench.out,bench.rc}. With --operator, joystick_player.py plays the steps of the array operator_steps
# into FIFO (the controller's evdev device; the last step may signal the controller through
# WORK/NAME.ctrl.pid), with its time 0 at the controller's start, so operator steps and bench fault times
# (bench time = player time + about 0.3 s) land where the case says whatever the start-up delays; its
# outputs are WORK/NAME.player.{log,out,rc}. The bench's PID is in WORK/NAME.bench.pid (for the player's
# signal steps). With --rss the controller's resident memory (VmRSS of /proc/PID/status) is sampled every
# 0.5 s into WORK/NAME.rss, "<CLOCK_REALTIME ns> <kB>" a line.
run_pair() {
	local name=$1 kill_at= down_at= run_scenario=$scenario fifo= player= rss= sampler=
	shift
	while [[ $# -gt 0 && $1 != -- ]]; do
		case $1 in
		--kill-at) kill_at=$2; shift 2 ;;
		--down-at) down_at=$2; shift 2 ;;
		--scenario) run_scenario=$2; shift 2 ;;
		--operator) fifo=$2; shift 2 ;;
		--rss) rss=1; shift ;;
		*) echo "run_pair: unknown $1" >&2; return 2 ;;
		esac
	done
	[[ ${1:-} == -- ]] && shift
	candump -L -r 8388608 vcan0 >"$work/$name.dump" 2>/dev/null &
	local dump=$!
	pids+=("$dump")
	sleep 0.2
	if [[ -n $fifo ]]; then
		"$py" "$here/joystick_player.py" "$fifo" "$work/$name.player.log" --wait-for "$work/$name.ctrl.pid" \
			"${operator_steps[@]}" >"$work/$name.player.out" 2>&1 &
		player=$!
		pids+=("$player")
		# The controller must open the FIFO after the player holds it open: a FIFO without a writer reads
		# as end of stream, which the driver takes for an unplugged device (latched).
		for _ in $(seq 200); do [[ -s $work/$name.player.log ]] && break; sleep 0.05; done
	fi
	"$bench" --scenario "$run_scenario" --truth "$work/$name.truth.csv" --duration 0 "$@" \
		>"$work/$name.bench.out" 2>&1 &
	local b=$!
	pids+=("$b")
	echo "$b" >"$work/$name.bench.pid"
	sleep 0.3
	"$controller" --scenario "$run_scenario" --log "$work/$name.ctrl.csv" --event-log "$work/$name.ctrl.db" \
		>"$work/$name.ctrl.out" 2>&1 &
	local c=$!
	pids+=("$c")
	if [[ -n $rss ]]; then
		# A builtin read of /proc and one sleep a sample: the sampler costs the guest's one CPU little.
		(
			while [[ -r /proc/$c/status ]]; do
				while read -r key kb _; do
					[[ $key == VmRSS: ]] && echo "${EPOCHREALTIME/./}000 $kb"
				done </proc/$c/status
				sleep 0.5
			done
		) >"$work/$name.rss" 2>/dev/null &
		sampler=$!
		pids+=("$sampler")
	fi
	[[ -n $player ]] && echo "$c" >"$work/$name.ctrl.pid.tmp" && mv "$work/$name.ctrl.pid.tmp" "$work/$name.ctrl.pid"
	if [[ -n $kill_at ]]; then
		sleep "$kill_at"
		kill -KILL "$c"
		echo "killed the controller (SIGKILL) after $kill_at s" >>"$work/$name.ctrl.out"
		sleep 1.5  # the drivers' watchdogs act; the bench keeps running and reporting
	elif [[ -n $down_at ]]; then
		sleep "$down_at"
		ip link set vcan0 down
		echo "vcan0 set down after $down_at s" >>"$work/$name.events"
	fi
	wait "$c"
	echo "exit $?" >"$work/$name.ctrl.rc"
	[[ -n $sampler ]] && wait "$sampler"
	if [[ -n $player ]]; then
		wait "$player"
		echo "exit $?" >"$work/$name.player.rc"
	fi
	[[ -n $down_at ]] && ip link set vcan0 up
	sleep 0.2
	kill -INT "$b"
	wait "$b"
	echo "exit $?" >"$work/$name.bench.rc"
	kill "$dump" 2>/dev/null
	wait "$dump" 2>/dev/null
	pids=()
}

# A scenario derived from the HIL one (absolute include), for in-process runs and variants.
variant() {
	local file=$work/$1.toml
	shift
	printf 'include = "%s"\n%s\n' "$scenario" "$*" >"$file"
	echo "$file"
}

# operator_variant NAME [MORE]: the scenario driven by an operator on the evdev FIFO $work/js.fifo (the
# states and restart cases): no run time limit, the longer watchdog and heartbeat timeout those cases
# explain, the deadman on key 288, the reset on 289, axis 0 on ABS code 0 over 0..1023, reopened 0.1 s after
# a loss; MORE (TOML) after that.
operator_variant() {
	variant "$1" "[can]
run_duration_s = 0
watchdog_cycles = 40
heartbeat_timeout_factor = 5
[joystick]
source = \"evdev\"
device = \"$work/js.fifo\"
deadman_code = 288
reset_code = 289
reopen_period_s = 0.1
[[joystick.axes]]
code = 0
min = 0
max = 1023
center = 512
dead_zone = 0.05
${2:-}"
}

# For the runs that judge accuracy and counters, not the heartbeat timeout: 5 heartbeat periods (500 ms)
# instead of 3. The controller drains the bus before it judges a heartbeat's age, so its own stalls cost
# nothing; but the bench, descheduled for 200 ms or more by a loaded host (seen inside User-Mode Linux),
# truly falls silent, and with a corrupted heartbeat (the faults case) less than that. hil.heartbeat,
# hil.kill and hil.bench_faults test the timeout itself.
patient=$'[can]\nheartbeat_timeout_factor = 5'

# One run of the case and its judgement: 0 passed, 1 failed, 77 not judged (the checker showed from the
# run's own logs that a stall of this host broke a precondition; INCONCLUSIVE in tests/hil/hilcheck/).
run_case() {
case $case_name in
tracking)
	# 10 s of closed loop (the joystick script's upstream run, its hold and the start of its downstream
	# run), so that the cycles a stalled host leaves undisturbed are enough to judge (hilcheck/tracking.py);
	# the same scenario in process (simulated HAL, virtual time) for the reference accuracy. The position
	# stream is authenticated (docs/position-datagram.md, version 2): a fresh key, mode 0600, named by the
	# controller's [can] position_key_file and the bench's --position-key-file.
	head -c 32 /dev/urandom >"$work/position.key"
	chmod 600 "$work/position.key"
	long=$(variant long "$patient"$'\nrun_duration_s = 10\nposition_key_file = "'"$work/position.key"'"')
	sim=$(variant sim $'[hal]\nkind = "sim"\n[sim]\nduration_s = 10')
	"$controller" --scenario "$sim" --log "$work/sim.csv" --quiet >"$work/sim.out" 2>&1 || { cat "$work/sim.out"; return 1; }
	run_pair bus --scenario "$long" -- --position-key-file "$work/position.key"
	rm -f "$work/position.key"  # not copied out with the outputs
	"${check[@]}" tracking "$work" bus "$work/sim.csv"
	;;
dbc)
	run_pair bus --
	"${check[@]}" dbc "$work" bus "$root/drivers/can/ema_coils.dbc"
	;;
kill)
	run_pair bus --kill-at 3 --
	"${check[@]}" kill "$work" bus "$scenario"
	;;
heartbeat)
	# Node 2 stops its heartbeat 3 s after the bench started (about 2.5 s into the controller's run).
	run_pair bus -- --heartbeat-stop 2:3.0
	"${check[@]}" heartbeat "$work" bus "$scenario" 2
	;;
faults)
	sim=$(variant sim $'[hal]\nkind = "sim"\n[sim]\nduration_s = 6')
	"$controller" --scenario "$sim" --log "$work/sim.csv" --quiet >"$work/sim.out" 2>&1 || { cat "$work/sim.out"; return 1; }
	# 1 % corrupted and 1 % repeated, both directions: below the controller's E2E fault threshold.
	run_pair bus --scenario "$(variant patient "$patient")" -- --seed 7 --rx-corrupt 0.01 --rx-repeat 0.01 --tx-corrupt 0.01 --tx-repeat 0.01
	"${check[@]}" faults "$work" bus "$work/sim.csv"
	;;
bench_faults)
	# The bench's own fault injection, one 3 s run each: over-temperature, a bus-off burst, a stale position.
	short=$(variant short $'[can]\nrun_duration_s = 3')
	run_pair overtemp --scenario "$short" -- --over-temperature 1:2.0
	run_pair busoff --scenario "$short" -- --bus-off 2.0:0.6
	run_pair stale --scenario "$short" -- --position-stop 2.0
	"${check[@]}" bench_faults "$work" "$root/config/hil_feasible_eq29_1d.toml"
	;;
supervisor_faults)
	# The supervisor's position and E2E faults injected through the bench, one 3 s run each, at bench time
	# 2.0 s (1-1.7 s into the controller's run, which starts 0.3 s after the bench and then waits for the
	# drivers; it tracks with current flowing by then):
	# - outside: axis 0 shifted by 0.2 m. The scenario leaves the workspace box at its default,
	#   [-0.05, 0.05] m; twice its width carries any position inside it to at least 0.15 m, outside.
	# - nan: NaN positions in datagrams that are otherwise valid (CRC, sequence).
	# - e2e: the CRC of every frame the nodes send corrupted for 0.5 s, longer than the heartbeat timeout
	#   (3 x 0.1 s): the heartbeat fault comes as well, and the E2E fault must come first.
	short=$(variant short $'[can]\nrun_duration_s = 3')
	at=2.0 shift_m=0.2 burst_s=0.5
	run_pair outside --scenario "$short" -- --position-offset "$at:$shift_m"
	run_pair nan --scenario "$short" -- --position-nan "$at"
	run_pair preop --scenario "$short" -- --pre-operational "2:$at"
	run_pair e2e --scenario "$short" -- --tx-corrupt-burst "$at:$burst_s"
	"${check[@]}" supervisor_faults "$work" "$short" "$at" "$shift_m" "$burst_s" 2
	;;
bad_input)
	# An interface that does not exist: a clear error naming it, non-zero exit, nothing sent.
	missing=$(variant missing $'[can]\ninterface = "vcan9"')
	"$controller" --scenario "$missing" >"$work/missing.out" 2>&1
	echo "exit $?" >"$work/missing.rc"
	# The interface goes down mid-run: safe state, no crash, a clean exit.
	run_pair down --down-at 3 --
	# The scripted operator never holds the deadman: 2 s idle, the never-armed verdict.
	idle=$(variant idle "$patient"$'\nrun_duration_s = 2\n[sim.joystick]\nscript = [[0.0, 0, 0.0]]')
	run_pair idle --scenario "$idle" --
	"${check[@]}" bad_input "$work"
	;;
foreign_sender)
	# A second sender on the setpoint identifier 0x201 (tests/hil/forger.py; a payload no controller sends,
	# its E2E trailer invalid): every 10 ms from before the controller starts (run "before"), then one
	# frame once the controller has commanded current for 0.2 s (run "after").
	short=$(variant short $'[can]\nrun_duration_s = 4')
	"$py" "$here/forger.py" vcan0 flood >"$work/before.forger.log" 2>&1 &
	local forger=$!
	pids+=("$forger")
	for _ in $(seq 100); do [[ -s $work/before.forger.log ]] && break; sleep 0.05; done
	run_pair before --scenario "$short" --
	kill "$forger"
	wait "$forger" 2>/dev/null
	"$py" "$here/forger.py" vcan0 when-tracking >"$work/after.forger.log" 2>&1 &
	forger=$!
	for _ in $(seq 200); do grep -q listening "$work/after.forger.log" 2>/dev/null && break; sleep 0.05; done
	run_pair after --scenario "$short" --
	wait "$forger"
	echo "exit $?" >>"$work/after.forger.log"
	"${check[@]}" foreign_sender "$work"
	;;
states)
	# The operator on the evdev joystick: a FIFO of struct input_event records. 1 axis on ABS_X, raw
	# 0..1023 centred at 512 (a FIFO has no EVIOCGABS, so the calibration is configured), deadman
	# BTN_TRIGGER (288), reset BTN_THUMB (289); no run time limit: the operator ends each run with SIGINT.
	# The device is opened again 0.1 s after a loss (default 0.5 s), so the re-plug below is back well before
	# the operator presses the deadman on it.
	# The drivers' setpoint watchdog is 40 cycles (200 ms) instead of the HIL file's 10, and the heartbeat
	# timeout 5 periods (500 ms) instead of 3: these runs are about the operator's states over 9 s each,
	# and a process descheduled for 100-300 ms by a loaded host (seen in User-Mode Linux) would otherwise
	# trip them; kill, heartbeat and bench_faults test those limits themselves.
	mkfifo "$work/js.fifo"
	ops=$(operator_variant states)
	# 1. The sequence (player time = the controller's; it is idle well before 1.5 s): arm, stick 1 s,
	#    centre, release (hold), arm again, device gone (hold), plugged in again, deadman (tracking), SIGINT.
	operator_steps=(0=ABS:0:512,KEY:288:0 1.5=KEY:288:1 2.0=ABS:0:768 3.0=ABS:0:512 3.5=KEY:288:0
		4.5=KEY:288:1 5.0=close 5.5=open 6.5=KEY:288:1 7.5=sigint:"$work/states.ctrl.pid")
	run_pair states --scenario "$ops" --operator "$work/js.fifo" --
	"$py" "$here/hil_states_check.py" sequence "$work" "$ops"
	status=$?
	# 2. Fault and operator reset: the bench falls silent for 0.8 s from its 4.0 s (about 3.7 s player
	#    time), so the drivers' heartbeats are lost: fault. A reset with the deadman held is refused; with
	#    it released the reset restarts the drivers (NMT reset) and the operator arms again.
	operator_steps=(0=ABS:0:512,KEY:288:0 1.5=KEY:288:1 5.0=KEY:289:1 5.1=KEY:289:0 5.5=KEY:288:0
		6.0=KEY:289:1 6.1=KEY:289:0 7.5=KEY:288:1 8.5=sigint:"$work/reset.ctrl.pid")
	silent_at=4.0
	run_pair reset --scenario "$ops" --operator "$work/js.fifo" -- --bus-off "$silent_at:0.8"
	"$py" "$here/hil_states_check.py" reset "$work" "$ops" "$silent_at"
	local rc=$?
	# A failure of either run wins over a run that could not be judged (77).
	if [[ $status -eq 1 || $rc -eq 1 ]]; then return 1; fi
	[[ $status -ne 0 ]] && return "$status"
	return "$rc"
	;;
flood)
	# A babbling node (ema-bench-sim --babble: 8-byte frames on 0x001 at the bus's pace, the bench's nodes
	# receiving by arbitration at [can] bitrate_bps) from bench time 3.0 s for 1.0 s while the operator
	# tracks: the controller latches "flood" from the load it measures, the coils go off by the drivers'
	# watchdog (the controller's frames wait in its queue behind the babbler); released, reset after the babble,
	# armed again. The states case's operator variant: its 40-cycle watchdog keeps host stalls from
	# tripping the drivers before the babble does.
	mkfifo "$work/js.fifo"
	ops=$(operator_variant flood)
	babble_at=3.0 babble_for=1.0
	operator_steps=(0=ABS:0:512,KEY:288:0 1.5=KEY:288:1 4.5=KEY:288:0 5.0=KEY:289:1 5.1=KEY:289:0
		6.5=KEY:288:1 7.5=sigint:"$work/flood.ctrl.pid")
	run_pair flood --scenario "$ops" --operator "$work/js.fifo" -- --babble "$babble_at:$babble_for"
	"$py" "$here/hil_states_check.py" flood "$work" "$ops" "$babble_at" "$babble_for"
	;;
igtl)
	# The tracker on OpenIGTLink (docs/openigtlink.md): the controller an OpenIGTLink server on 18944
	# (Slicer-style), the bench's tracker a client publishing TRANSFORM in mm with its CLOCK_MONOTONIC
	# stamps (clock = "same": one host). First the tracking comparison: the same 10 s run with datagrams
	# and with OpenIGTLink, and the in-process reference. Then the tracker restarted at bench time 3.5 s:
	# for 1.0 s against the HIL file's 0.25 s position timeout and starvation limit (the stale fault,
	# latched), and for 0.3 s with both limits at 1 s (no fault: the bench reconnects within its 0.2 s
	# period and the stream resumes).
	igtl_conf=$'position_source = "openigtlink"\n[igtl]\nrole = "server"\nport = 18944\nclock = "same"'
	sim=$(variant sim $'[hal]\nkind = "sim"\n[sim]\nduration_s = 10')
	"$controller" --scenario "$sim" --log "$work/sim.csv" --quiet >"$work/sim.out" 2>&1 || { cat "$work/sim.out"; return 1; }
	# The two accuracy runs, like the states case, allow the drivers' setpoint watchdog 40 cycles (200 ms)
	# instead of 10: they judge accuracy over the cycles a stall left undisturbed, and a controller
	# descheduled past 50 ms by the loaded host would otherwise trip it; hil.kill tests the watchdog.
	accuracy="$patient"$'\nrun_duration_s = 10\nwatchdog_cycles = 40'
	run_pair udp --scenario "$(variant udp "$accuracy")" --
	run_pair igtl --scenario "$(variant igtl "$accuracy"$'\n'"$igtl_conf")" -- --igtl client:127.0.0.1:18944
	# The restart at bench time 3.5 s: the controller, started 0.3 s after the bench and slower to come up
	# on a loaded host, is tracking by then (a restart before it tracked is not judged: hilcheck/igtl.py).
	short="$patient"$'\nrun_duration_s = 6\n'"$igtl_conf"
	run_pair stale --scenario "$(variant stale "$short")" -- --igtl client:127.0.0.1:18944 --igtl-restart 3.5:1.0
	run_pair recover --scenario "$(variant recover "$short"$'\n[supervisor]\nposition_timeout_s = 1\n[estimator]\nstarvation_s = 1')" \
		-- --igtl client:127.0.0.1:18944 --igtl-restart 3.5:0.3
	"${check[@]}" igtl "$work" "$work/sim.csv" 3.5 1.0 0.3
	;;
tracker_clock)
	# A tracking computer with its own clock (docs/clock-sync.md): the same 10 s closed loop twice, first
	# with the bench stamping on CLOCK_MONOTONIC and position_clock = "same" (synchronized clocks), then
	# with the bench's tracker clock 0.5 s ahead of CLOCK_MONOTONIC, 100 ppm fast and set ahead by 20 ms at
	# bench time 4 s (about 3 s into the closed loop, so that the estimate's window has filled before it
	# and has turned over by the end: 256 frames, 2.56 s at 100 Hz), with position_clock = "estimated".
	# The in-process run is the reference the stall windows are cut by (hil.tracking). The accuracy runs'
	# 40-cycle setpoint watchdog as in hil.igtl.
	sim=$(variant sim $'[hal]\nkind = "sim"\n[sim]\nduration_s = 10')
	"$controller" --scenario "$sim" --log "$work/sim.csv" --quiet >"$work/sim.out" 2>&1 || { cat "$work/sim.out"; return 1; }
	accuracy="$patient"$'\nrun_duration_s = 10\nwatchdog_cycles = 40'
	# The estimate maps a stamp to its image's instant plus the smallest image-to-arrival delay, which
	# one-way stamps cannot tell from the offset (docs/clock-sync.md); of it the controller is told the
	# tracker's processing time, [can] position_min_delay_s: the bench's [sim.sensor] latency_s.
	offset_s=0.5 drift_ppm=100 step_at_s=4.0 step_s=0.020
	min_delay_s=$("$py" -c "import sys; sys.path.insert(0, sys.argv[1]); from hilcheck.scenario import scenario
print(scenario(sys.argv[2])['sim']['sensor']['latency_s'])" "$here" "$scenario") || return 1
	run_pair same --scenario "$(variant same "$accuracy"$'\nposition_clock = "same"')" --
	run_pair tracker --scenario "$(variant tracker "$accuracy"$'\nposition_clock = "estimated"\nposition_min_delay_s = '"$min_delay_s")" -- \
		--tracker-clock "$offset_s:$drift_ppm:$step_at_s:$step_s"
	"${check[@]}" tracker_clock "$work" "$work/sim.csv" "$offset_s" "$drift_ppm" "$step_at_s" "$step_s"
	;;
chaos | chaos-long)
	# Closed loop under a seeded random schedule of faults (tests/hil/chaos_schedule.py, docs/hil.md
	# hil.chaos): frame faults both ways all along (ema-bench-sim --rx-/--tx- shares, below the
	# controller's E2E threshold) and in bursts, node faults, tracker faults (the bench's --schedule), and
	# SIGSTOP/SIGCONT of the controller or the bench (the player's signal steps), each followed by the
	# operator's reset on the evdev FIFO and a re-arm. chaos: every kind once (about 40 s of closed loop);
	# chaos-long: 10 minutes. The states case's operator variant (40-cycle watchdog, heartbeat timeout 5
	# periods, see there), the controller's memory sampled throughout.
	# The workspace box is ten times the default's, [-0.5, 0.5] m: after each fault the flow carries the
	# robot downstream while the coils are off (3 mm/s, about 6 mm a fault: 60 mm in the short form), and
	# in the long form the operator, who steers it back upstream after the re-arm by the time it was off
	# (chaos_schedule.py --steer), does so blind; the box leaves room for what that misses over 10 minutes.
	# position-offset shifts by twice its width.
	mkfifo "$work/js.fifo"
	ops=$(operator_variant chaos $'[supervisor]\nworkspace_min_m = [-0.5]\nworkspace_max_m = [0.5]')
	local form=(--each-once)
	[[ $case_name == chaos-long ]] && form=(--duration 600 --steer)
	"$py" "$here/chaos_schedule.py" "$ops" "$work/chaos" "$work/chaos" --seed "$chaos_seed" "${form[@]}" || return 1
	mapfile -t operator_steps <"$work/chaos.steps"
	local share=0.005
	run_pair chaos --scenario "$ops" --operator "$work/js.fifo" --rss -- --seed "$chaos_seed" \
		--rx-corrupt $share --rx-repeat $share --rx-drop 0.002 --rx-delay $share \
		--tx-corrupt $share --tx-repeat $share --tx-drop 0.002 --tx-delay $share --schedule "$work/chaos.sched"
	# chaos-long is judged outside the guest (above), on the copied outputs.
	[[ $case_name == chaos-long ]] || "$py" "$here/hil_chaos_check.py" "$work" "$ops" "$work/chaos.plan.json"
	;;
restart)
	# A restart after a crash comes up disarmed. The operator on the evdev FIFO (the states case's
	# joystick) arms and tracks; the controller is killed (SIGKILL) while tracking and started again on
	# the same FIFO while the operator still holds the deadman (a held stick shows only autorepeats,
	# value 2: the FIFO has no EVIOCGKEY to ask); it must command zero current until the deadman is
	# released and pressed again. The drivers' watchdogs latched at the kill; the restarted controller
	# resets those nodes at its start and starts them on their boot-up (docs/can-protocol.md, NMT states),
	# so no operator reset is pressed: the release and the fresh press are all it takes.
	# Player time 0 = the first controller's start.
	mkfifo "$work/js.fifo"
	ops=$(operator_variant restart)
	kill_at=3.0 restart_at=4.0
	operator_steps=(0=ABS:0:512,KEY:288:0 1.5=KEY:288:1 2.0=ABS:0:768
		4.5=KEY:288:2 5.0=KEY:288:2 5.5=KEY:288:2 6.0=KEY:288:2 6.5=KEY:288:2
		7.0=KEY:288:0,ABS:0:512 9.0=KEY:288:1 10.0=sigint:"$work/restart2.ctrl.pid")
	candump -L -r 8388608 vcan0 >"$work/restart2.dump" 2>/dev/null &
	pids+=($!)
	sleep 0.2
	"$py" "$here/joystick_player.py" "$work/js.fifo" "$work/restart2.player.log" --wait-for "$work/restart1.ctrl.pid" \
		"${operator_steps[@]}" >"$work/restart2.player.out" 2>&1 &
	local player=$!
	pids+=("$player")
	for _ in $(seq 200); do [[ -s $work/restart2.player.log ]] && break; sleep 0.05; done
	"$bench" --scenario "$ops" --truth "$work/restart2.truth.csv" --duration 0 >"$work/restart2.bench.out" 2>&1 &
	local b=$!
	pids+=("$b")
	sleep 0.3
	"$controller" --scenario "$ops" --log "$work/restart1.ctrl.csv" >"$work/restart1.ctrl.out" 2>&1 &
	local c1=$!
	pids+=("$c1")
	local t0=$EPOCHREALTIME
	echo "$c1" >"$work/restart1.ctrl.pid"
	sleep "$kill_at"
	kill -KILL "$c1"
	wait "$c1"
	echo "exit $?" >"$work/restart1.ctrl.rc"
	# The second start at player time restart_at, whatever the first took to start.
	sleep "$("$py" -c "import sys; print(max(0.0, $restart_at - ($EPOCHREALTIME - $t0)))")"
	"$controller" --scenario "$ops" --log "$work/restart2.ctrl.csv" >"$work/restart2.ctrl.out" 2>&1 &
	local c2=$!
	pids+=("$c2")
	echo "$c2" >"$work/restart2.ctrl.pid"
	wait "$c2"
	echo "exit $?" >"$work/restart2.ctrl.rc"
	wait "$player"
	echo "exit $?" >"$work/restart2.player.rc"
	kill -INT "$b"
	wait "$b"
	kill "${pids[0]}" 2>/dev/null
	pids=()
	"$py" "$here/hil_restart_check.py" "$work" "$ops"
	;;
*)
	echo "unknown case $case_name" >&2
	return 2
	;;
esac
}

# A run that could not be judged is run again, up to 3 runs in all; still unjudged after that fails: a
# test that a loaded host keeps from judging must not read as a pass.
attempt=1 attempts=3
[[ $case_name == chaos-long ]] && attempts=1  # 10 minutes a run: one, and its verdict as it is
while :; do
	run_case
	rc=$?
	[[ $rc -eq 77 && $attempt -lt $attempts ]] || break
	echo "hil_test.sh: $case_name: run $attempt not judged (a stall of this host broke a precondition); again"
	attempt=$((attempt + 1))
	for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
	pids=()
	find "$work" -mindepth 1 -delete
done
if [[ $rc -eq 77 && $attempts -gt 1 ]]; then
	echo "hil_test.sh: $case_name: not judged in $attempt runs: this host stalls too much for the case"
	rc=1
fi
exit "$rc"
