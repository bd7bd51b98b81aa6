#!/usr/bin/python3
"""The seeded schedule of a chaos run (hil.chaos, tests/hil/hil_test.sh chaos and chaos-long): which fault
comes when, for how long, and the operator's reset after each, written for the three parties that act on
it and for the judge.

  chaos_schedule.py SCENARIO PREFIX PIDS --seed N (--each-once | --duration S) [--steer]

SCENARIO is the run's scenario (its numbers size the faults below); PIDS the prefix of the PID files
(PIDS.ctrl.pid, PIDS.bench.pid) the signal steps name. Writes
  PREFIX.sched      the bench's faults, ema-bench-sim --schedule (bench/fault_schedule.hpp), bench time;
  PREFIX.steps      the operator's steps, one a line, for joystick_player.py (player time: 0 at the
                    controller's start), SIGSTOP/SIGCONT of either process and the final SIGINT included;
  PREFIX.plan.json  every fault with its kind, node, start and length, for hilcheck/chaos.py.
--each-once: every kind once in a seeded order (the CI form); --duration S: kinds drawn at random until
the player's time reaches S seconds (the long form). --steer: the operator steers the robot back upstream
after each re-arm (below); without it the robot is left where the flow carried it (about 6 mm a fault: the
short form's ten stay well inside the scenario's box).

Each fault slot, at player time t while the operator tracks: the fault for D seconds; the deadman released
0.3 s after it ends, the reset pressed 0.5 s after (0.1 s long: a reset is refused with the deadman held,
docs/hil.md hil.states), the deadman pressed again 1.1 s after the reset (the drivers' NMT reset, boot-up and
start took 0.1-0.2 s in these runs); then, with --steer, the operator steers the robot back upstream: while the coils
were off (from the fault to the re-arm, D + 1.6 s) the flow carried it downstream by its mean speed times
that time, and the stick held full upstream moves the reference at max_speed_mps, for the time that takes
back (without seeing the robot: the pulsatile flow and the detection's latency leave a few mm a fault,
which the scenario's workspace box must allow); then 0.5 s of tracking with the stick centred (1 s
without --steer) before the next slot.
"""
import argparse
import json
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilcheck.scenario import scenario  # noqa: E402

# The bench starts 0.3 s before the controller (hil_test.sh run_pair), and the player's time 0 is the
# controller's start: a fault the bench injects at bench time t + BENCH_LEAD_S lands at player time t
# (within the bench's own start-up, tens of ms; the judge uses the real epochs, never this number).
BENCH_LEAD_S = 0.3
ARM_AT_S = 1.5         # the first deadman press (the controller is idle well before: hil.states)
FIRST_FAULT_S = 3.0
RELEASE_AFTER_S = 0.3  # after the fault ends
RESET_AFTER_S = 0.5
RESET_HOLD_S = 0.1
REARM_AFTER_S = 1.6
SETTLE_S = 0.5         # of tracking with the stick centred before the next fault

DEADMAN_DOWN, DEADMAN_UP, RESET_DOWN, RESET_UP = "KEY:288:1", "KEY:288:0", "KEY:289:1", "KEY:289:0"
# The stick on ABS code 0 over 0..1023 (hil_test.sh operator_variant): centred, and full deflection either way.
CENTRE, FULL_NEGATIVE, FULL_POSITIVE = "ABS:0:512", "ABS:0:0", "ABS:0:1023"


def spans(sc):
    """[kind: (shortest, longest) D in seconds]: every span long enough that the fault must be detected on
    an unloaded host, by the scenario's own numbers, with 100 ms to spare (tx-corrupt: 30 ms); at most a few
    hundred ms beyond."""
    can, sup, est = sc["can"], sc.get("supervisor", {}), sc.get("estimator", {})
    period = 1.0 / sc["loop"]["rate_hz"]
    watchdog = can["watchdog_cycles"] * period                       # the drivers' setpoint watchdog
    hb_timeout = can["heartbeat_period_s"] * can.get("heartbeat_timeout_factor", 3.0)
    stale = min(sup.get("position_timeout_s", 0.05), est.get("starvation_s", 0.05))
    sensor = 1.0 / sc["sim"]["sensor"]["rate_hz"]
    short = (0.2, 0.5)
    return {
        "rx-corrupt": (watchdog + 0.1, watchdog + 0.3),         # setpoints lost until the watchdog expires
        # 12 failures in 120 ms fill the E2E bucket (hilcheck/chaos.py e2e_fill_s); 30-130 ms to spare only,
        # since the bucket drains slowly (a reset is refused until it has)
        "tx-corrupt": (0.15, 0.25),
        "heartbeat-stop": (hb_timeout + 0.1, hb_timeout + 0.4),
        "over-temperature": short,
        "pre-operational": short,
        "position-nan": short,
        "position-offset": short,
        "position-stop": (stale + sensor + 0.1, stale + 0.35),
        "stop-controller": (watchdog + 0.1, watchdog + 0.4),   # SIGSTOP: the drivers' watchdog acts
        "stop-bench": (stale + sensor + 0.1, stale + 0.35),    # SIGSTOP: tracker and nodes silent
    }


NODE_KINDS = ("heartbeat-stop", "over-temperature", "pre-operational")


def offset_m(sc):
    """The shift of position-offset: twice the workspace box's width on axis 0 (hil.supervisor_faults), so
    that any position inside the box lands outside it."""
    sup = sc.get("supervisor", {})
    lo, hi = sup.get("workspace_min_m", [-0.05])[0], sup.get("workspace_max_m", [0.05])[0]
    return round(2 * (hi - lo), 6)


def steer_back(sc, off_s):
    """(stick step, seconds): the stick full upstream for as long as the reference, at max_speed_mps, takes
    to make up what the mean flow carried the robot in off_s seconds with the coils off."""
    v0 = sc["sim"]["flow"]["mean_mps"]
    axis_ok = sc["sim"]["flow"].get("axis", 0) == 0
    if v0 == 0 or not axis_ok:
        return None, 0.0
    return (FULL_NEGATIVE if v0 > 0 else FULL_POSITIVE), abs(v0) * off_s / sc["limits"]["max_speed_mps"]


def bucket_drain_s(sc, d):
    """[s] after a tx-corrupt burst of d seconds until the controller's E2E bucket is back at its limit, so
    that the reset is accepted (a reset is refused while a fault is present, firmware/supervisor.cpp): every
    status and heartbeat frame of the burst a rejection (channels / status period + nodes / heartbeat
    period a second), drained by e2e_fault_count per e2e_window_s of loop cycles; 1.5 times that, since a
    loaded guest runs about two thirds of its cycles (docs/hil.md, Timing), which is what drains it."""
    can, sup = sc["can"], sc.get("supervisor", {})
    rate = len(sc["coils"]["current_limit_a"]) / can["status_period_s"] + len(can["node_ids"]) / can["heartbeat_period_s"]
    count = sup.get("e2e_fault_count", 10)
    leak = count / sup.get("e2e_window_s", 1.0)
    return 1.5 * max(0.0, rate * d - count) / leak


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("prefix")
    ap.add_argument("pids")
    ap.add_argument("--seed", type=int, required=True)
    form = ap.add_mutually_exclusive_group(required=True)
    form.add_argument("--each-once", action="store_true")
    form.add_argument("--duration", type=float)
    ap.add_argument("--steer", action="store_true")
    a = ap.parse_args()
    sc = scenario(a.scenario)
    rng = random.Random(a.seed)
    table = spans(sc)
    kinds = sorted(table)
    order = rng.sample(kinds, len(kinds)) if a.each_once else None
    steps = [(0.0, CENTRE + "," + DEADMAN_UP), (ARM_AT_S, DEADMAN_DOWN)]
    sched, plan = [], []
    t = FIRST_FAULT_S
    while True:
        if order is not None:
            if len(plan) == len(order):
                break
            kind = order[len(plan)]
        else:
            kind = rng.choice(kinds)
        lo, hi = table[kind]
        d = round(rng.uniform(lo, hi), 3)
        if order is None and t + d + REARM_AFTER_S + SETTLE_S + 5.0 > a.duration:
            break
        fault = {"kind": kind, "at_player_s": round(t, 3), "for_s": d}
        if kind in NODE_KINDS:
            fault["node"] = rng.choice(sc["can"]["node_ids"])
        if kind.startswith("stop-"):
            pidfile = f"{a.pids}.{'ctrl' if kind == 'stop-controller' else 'bench'}.pid"
            steps += [(t, f"sigstop:{pidfile}"), (t + d, f"sigcont:{pidfile}")]
        else:
            fault["at_bench_s"] = round(t + BENCH_LEAD_S, 3)
            arg = {"heartbeat-stop": fault.get("node"), "over-temperature": fault.get("node"),
                   "pre-operational": fault.get("node"), "position-offset": offset_m(sc)}.get(kind)
            sched.append(f"{fault['at_bench_s']:.3f} {d:.3f} {kind}" + (f" {arg}" if arg is not None else ""))
        end = t + d
        # After a tx-corrupt burst the operator presses the reset again while the fault stays (a press
        # outside the fault state does nothing, firmware/supervisor.cpp): once after the bucket's drain
        # time and once after twice that, for a guest that runs fewer cycles.
        drain = bucket_drain_s(sc, d) if kind == "tx-corrupt" else 0.0
        presses = [end + RESET_AFTER_S] + ([end + RESET_AFTER_S + drain, end + RESET_AFTER_S + 2 * drain]
                                           if drain > 0 else [])
        wait = presses[-1] - presses[0]
        rearm = end + REARM_AFTER_S + wait
        steps.append((end + RELEASE_AFTER_S, DEADMAN_UP))
        for p in presses:
            steps += [(p, RESET_DOWN), (p + RESET_HOLD_S, RESET_UP)]
        steps.append((rearm, DEADMAN_DOWN))
        stick, push_s = steer_back(sc, d + REARM_AFTER_S + wait) if a.steer else (None, SETTLE_S)
        if stick:
            steps += [(rearm + 0.1, stick), (rearm + 0.1 + push_s, CENTRE)]
        plan.append(fault)
        t = rearm + 0.1 + push_s + SETTLE_S
    steps.append((t, f"sigint:{a.pids}.ctrl.pid"))
    with open(a.prefix + ".sched", "w") as f:
        f.write(f"# chaos schedule, seed {a.seed}: bench time, span, fault\n" + "".join(x + "\n" for x in sched))
    with open(a.prefix + ".steps", "w") as f:
        f.write("".join(f"{s:.3f}={w}\n" for s, w in steps))
    with open(a.prefix + ".plan.json", "w") as f:
        json.dump({"seed": a.seed, "faults": plan, "end_player_s": round(t, 3), "spans": table}, f, indent=1)
    print(f"chaos schedule: seed {a.seed}, {len(plan)} faults, SIGINT at player time {t:.1f} s")


if __name__ == "__main__":
    main()
