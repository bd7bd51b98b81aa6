#!/usr/bin/python3
"""Judges tests/hil/hil_states.sh: the supervisor's state sequence driven by the evdev operator.

  hil_states_check.py WORK SCENARIO

WORK holds states.dump (candump -L, CLOCK_REALTIME), states.ctrl.csv / .out / .rc (the controller's log,
summary, exit status), states.player.log (CLOCK_REALTIME instant of each operator step), states.sigint
and states.bench.out. Every instant is put on the loop's time axis with the controller's epoch on
CLOCK_REALTIME (its summary's "loop epoch" line). Bounds come from the scenario's numbers and from the
largest gap between the loop's cycles around each event (User-Mode Linux on a shared host stalls).
"""
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hil_check import (done, fail, ok, read_csv, read_dump, scenario,  # noqa: E402
                       setpoint_counts, summary_value)

IDLE, TRACKING, HOLD, FAULT, SHUTDOWN = 2, 3, 4, 5, 6
NMT_STOP = 0x02
# The player's stick: raw 768 on 0..1023 centred at 512 with dead zone 0.05 (hil_states.sh):
# (768 - 512) / (1023 - 512) = 256/511 of the half-range, less the dead zone, rescaled to 0..1.
DEFLECTION = (256.0 / 511.0 - 0.05) / 0.95


def main():
    work, scenario_path = sys.argv[1], sys.argv[2]
    sc = scenario(scenario_path)
    period = 1.0 / sc["loop"]["rate_hz"]
    vmax = sc["limits"]["max_speed_mps"]
    p = lambda name: os.path.join(work, "states." + name)  # noqa: E731

    ctrl_out = open(p("ctrl.out")).read()
    rc = open(p("ctrl.rc")).read().split()[1]
    (ok if rc == "0" else fail)(f"controller exit status {rc} after SIGINT")
    epoch_line = summary_value(p("ctrl.out"), "loop epoch")
    if epoch_line is None or "CLOCK_REALTIME" not in epoch_line:
        fail("no loop epoch on CLOCK_REALTIME in the controller's summary")
        print(ctrl_out)
        done()
    epoch_rt = int(re.search(r"(\d+) ns CLOCK_REALTIME", epoch_line).group(1))
    loop_t = lambda ns: (ns - epoch_rt) * 1e-9  # noqa: E731

    steps = []
    for line in open(p("player.log")):
        ns, what = line.split(maxsplit=1)
        steps.append((loop_t(int(ns)), what.strip()))
    # SIGINT was sent between these two instants (microseconds on CLOCK_REALTIME).
    sig_before, sig_after = (loop_t(int(v) * 1000) for v in open(p("sigint")).read().split())
    sigint = sig_before
    at = {}
    for t, what in steps:
        at.setdefault(what, t)  # the first time each step was played
    t_press1, t_stick, t_centre = at["KEY:288:1"], at["ABS:0:768"], at["ABS:0:512"]
    t_release = at["KEY:288:0"]
    t_press2 = [t for t, w in steps if w == "KEY:288:1"][1]
    t_close = at["close"]
    print(f"operator on loop time: deadman {t_press1:.3f} s, stick {t_stick:.3f}-{t_centre:.3f} s, release "
          f"{t_release:.3f} s, deadman {t_press2:.3f} s, device gone {t_close:.3f} s, SIGINT {sigint:.3f} s")

    rows = read_csv(p("ctrl.csv"))
    t = [float(r["t_s"]) for r in rows]
    state = [int(r["state"]) for r in rows]
    faults = [int(r["faults"]) for r in rows]
    yd = [float(r["yd0_m"]) for r in rows]
    y = [float(r["y0_m"]) for r in rows]
    m = re.search(r"telemetry\s+(\d+) records written, (\d+) dropped", ctrl_out)
    written, dropped = (int(m.group(1)), int(m.group(2))) if m else (-1, -1)
    (ok if written == len(rows) and dropped == 0 else fail)(
        f"log flushed at shutdown: {len(rows)} rows, summary {written} written, {dropped} dropped")

    # The loop's timing as telemetry: a row per second, the last one at the end matching the summary.
    timing = read_csv(p("ctrl.timing.csv")) if os.path.exists(p("ctrl.timing.csv")) else []
    m = re.search(r"^loop: (\d+) cycles", ctrl_out, re.M)
    run_s = t[-1] - t[0] if t else 0.0
    (ok if timing and m and int(timing[-1]["cycles"]) == int(m.group(1)) and len(timing) >= int(run_s) else fail)(
        f"timing log: {len(timing)} rows over {run_s:.1f} s, last cycles "
        f"{timing[-1]['cycles'] if timing else '?'} (summary {m.group(1) if m else '?'}), wake p99 "
        f"{timing[-1]['wake_p99_us'] if timing else '?'} us")

    # 1. The sequence of states, runs collapsed: [waiting,] idle, tracking, hold, tracking, hold, shutdown.
    seq = [s for k, s in enumerate(state) if k == 0 or s != state[k - 1]]
    want = [IDLE, TRACKING, HOLD, TRACKING, HOLD, SHUTDOWN]
    (ok if seq in (want, [1] + want) else fail)(f"state sequence {seq} (expected [1,] {want})")
    (ok if not any(faults) else fail)(f"no fault latched in {len(rows)} cycles (joystick loss is a hold)")
    (ok if "joystick                evdev, end of stream" in ctrl_out else fail)(
        "summary: the joystick ended as end of stream")

    def first(cond, after):
        return next((k for k in range(len(rows)) if t[k] >= after - 0.002 and cond(k)), None)

    def gap_around(k, before=0.5):
        # The largest gap between the cycles before row k (and k itself): a stall delays detection by it.
        ts = [t[j] for j in range(len(rows)) if t[k] - before <= t[j] <= t[k]]
        return max((b - a for a, b in zip(ts, ts[1:])), default=period)

    def transition(name, cause_t, to_state):
        # Reacts in the first cycle that reads the event: within one period plus the largest cycle gap.
        # (-2 ms: the player stamps its log just after the write, so a cycle can read it a moment before.)
        k = first(lambda j: state[j] == to_state, cause_t)
        if k is None:
            fail(f"{name}: never reached state {to_state}")
            return None
        bound = period + gap_around(k)
        (ok if -0.002 <= t[k] - cause_t <= bound else fail)(
            f"{name}: state {state[k - 1]} -> {to_state} {(t[k] - cause_t) * 1e3:.1f} ms after the operator "
            f"(bound {bound * 1e3:.1f} ms: a period + the largest cycle gap)")
        return k

    k_track = transition("deadman pressed", t_press1, TRACKING)
    k_hold = transition("deadman released", t_release, HOLD)
    k_track2 = transition("deadman pressed again", t_press2, TRACKING)
    k_lost = transition("joystick gone", t_close, HOLD)
    k_shut = first(lambda j: state[j] == SHUTDOWN, sigint)
    (ok if k_shut is not None and k_shut == len(rows) - 1 else fail)(
        f"shutdown: the last logged cycle is the shutdown cycle "
        f"({(t[k_shut] - sigint) * 1e3:.1f} ms after SIGINT)" if k_shut is not None else "shutdown: not logged")
    if None in (k_track, k_hold, k_track2, k_lost):
        done()

    # 2. Bumpless: tracking starts with the reference at the estimate (no deflection: the shaper holds it
    # exactly; at most one step of the largest speed, vmax * period, is allowed).
    e0 = abs(yd[k_track] - y[k_track])
    (ok if e0 <= vmax * period else fail)(
        f"bumpless start: |y_d - y| = {e0 * 1e6:.3f} um at the first tracking cycle (bound vmax T = "
        f"{vmax * period * 1e6:.3f} um)")

    # 3. The stick moves the reference: the shaper integrates deflection x vmax per cycle of its nominal
    # period (cycles lost to a stall do not move it) through a filter of unit DC gain, so once settled
    # the displacement is DEFLECTION x vmax x period x (tracking cycles that read the deflection).
    # Tolerance: two cycles at the edges of the window.
    # Measured at the end of the hold, when the reference has long settled.
    n_defl = sum(1 for k in range(k_track, k_hold) if t_stick - 0.002 <= t[k] <= t_centre + 0.002)
    moved = yd[k_track2 - 1] - yd[k_track]
    want_moved = DEFLECTION * vmax * period * n_defl
    tol = 2 * DEFLECTION * vmax * period
    (ok if abs(moved - want_moved) <= tol else fail)(
        f"stick: reference moved {moved * 1e6:.1f} um over {n_defl} cycles, expected {want_moved * 1e6:.1f} +- "
        f"{tol * 1e6:.1f} um (deflection {DEFLECTION:.4f} x {vmax * 1e3:g} mm/s)")
    sign_ok = moved > 0
    (ok if sign_ok else fail)("stick: positive deflection moved the reference in +x")

    # 4. Hold: the reference stays where it stopped (it had stopped before the release), and the robot is
    # held with current against the blood's drag.
    # What is left of the stop after the stick was centred: the shaper is a critically damped filter
    # (wn = e a_max / (2 v_max), control/reference_shaper.cpp) that was at v0 = DEFLECTION vmax with no
    # acceleration; with v_t = 0 its velocity is v0 (1 + wn t) exp(-wn t), whose integral from shaper
    # time t on is v0 (2/wn + t) exp(-wn t). Shaper time runs one nominal period per cycle, so t counts
    # the cycles from the centring to the release. Margin: 10 % and 0.1 um (the log's rounding).
    wn = math.e * sc["limits"]["max_accel_mps2"] / (2.0 * vmax)
    v0 = DEFLECTION * vmax
    n_settle = sum(1 for k in range(k_track, k_hold) if t[k] > t_centre + 0.002)
    ts = n_settle * period
    residual = v0 * (2.0 / wn + ts) * math.exp(-wn * ts)
    drift = max(abs(yd[k] - yd[k_hold]) for k in range(k_hold, k_track2))
    bound = 1.1 * residual + 1e-7
    (ok if drift <= bound else fail)(
        f"hold: reference moved {drift * 1e6:.3f} um after the release (bound {bound * 1e6:.3f} um: the stop's "
        f"remainder after {n_settle} cycles)")
    tail = [yd[k] for k in range(k_hold, k_track2) if t[k] >= t[k_track2] - 0.2]
    (ok if tail and max(tail) - min(tail) <= 1e-7 else fail)(
        f"hold: at rest over the last 0.2 s of the hold (spread {(max(tail) - min(tail)) * 1e9 if tail else -1:.1f} nm)")

    # 5. From the capture: zero current while idle, current while held, the safe state at shutdown.
    frames = read_dump(p("dump"))
    cap = [(loop_t(int(round(ts * 1e9))), i, d) for ts, i, d in frames]
    sp = [(tt, setpoint_counts(d)) for tt, i, d in cap if 0x201 <= i <= 0x204 and len(d) == 8]
    idle_sp = [c for tt, c in sp if tt < t[k_track] - 0.002]
    (ok if idle_sp and all(all(v == 0 for v in c) for c in idle_sp) else fail)(
        f"idle: {len(idle_sp)} setpoint frames before arming, all zero")
    syncs_idle = sum(1 for tt, i, _ in cap if i == 0x080 and tt < t[k_track])
    cycles_idle = sum(1 for k in range(k_track) if state[k] in (1, IDLE))
    (ok if syncs_idle >= cycles_idle - 2 else fail)(
        f"idle: zero setpoints sent every cycle ({syncs_idle} SYNCs for {cycles_idle} idle cycles)")
    hold_sp = [c for tt, c in sp if t[k_hold] < tt < t[k_track2]]
    lost_sp = [c for tt, c in sp if t[k_lost] < tt < sigint]
    (ok if any(any(v != 0 for v in c) for c in hold_sp) else fail)(
        f"hold: current commanded while held ({len(hold_sp)} setpoint frames)")
    (ok if any(any(v != 0 for v in c) for c in lost_sp) else fail)(
        f"joystick gone: still held with current ({len(lost_sp)} setpoint frames)")
    # SIGINT went out between sig_before and sig_after: the first all-zero setpoint after sig_before must
    # come within 2 cycles of sig_after, and everything from then on stay zero.
    after = [(tt, c) for tt, c in sp if tt >= sigint]
    z = next((k for k, (_, c) in enumerate(after) if all(v == 0 for v in c)), None)
    nmt_stop = [tt for tt, i, d in cap if i == 0x000 and len(d) >= 1 and d[0] == NMT_STOP and tt >= sigint]
    (ok if nmt_stop else fail)("shutdown: NMT stop sent after SIGINT")
    if z is None:
        fail(f"shutdown: no all-zero setpoint among the {len(after)} frames after SIGINT")
    else:
        syncs = sum(1 for tt, i, _ in cap if i == 0x080 and sig_after <= tt < after[z][0])
        (ok if syncs <= 2 else fail)(f"shutdown: zero current {syncs} cycle(s) after SIGINT (bound 2)")
        later = after[z:]
        (ok if all(all(v == 0 for v in c) for _, c in later) else fail)(
            f"shutdown: all {len(later)} setpoint frame(s) from then on are zero")
        (ok if nmt_stop and nmt_stop[0] >= after[z][0] else fail)("shutdown: NMT stop after the zero setpoints")
    bench_out = open(p("bench.out")).read()
    nodes = re.findall(r"bench node (\d+): state 0x([0-9a-f]+) latched (\d)", bench_out)
    (ok if nodes and all(s == "04" and latch == "0" for _, s, latch in nodes) else fail)(
        f"bench: every node stopped by NMT, none latched by its watchdog: {nodes}")
    done()


if __name__ == "__main__":
    main()
