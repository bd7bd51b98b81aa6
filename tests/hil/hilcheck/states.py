"""hil.states: the supervisor's states driven by the evdev operator, two runs (hil_states_check.py sequence
and reset). Bounds come from the scenario's numbers and from the largest gap between the loop's cycles
around each event (User-Mode Linux on a shared host stalls)."""
import bisect
import math
import os
import re
import sqlite3

from . import fault_bits
from .operator_run import (DEADMAN_DOWN, DEADMAN_UP, DEFLECTION, FAULT, HOLD, IDLE, NMT_RESET, NMT_START, NMT_STOP,
                           RESET_DOWN, RESET_UP, SHUTDOWN, SLACK, TRACKING, WAITING, zero)
from .report import done, fail, inconclusive, ok
from .run import frames_by_cycle, no_fault_since, read_csv


def check_logs(r, stopped_s=0.0):
    """The log flushed whole at shutdown, and the timing log's row a second; stopped_s: how long the
    controller was stopped by a signal (hil.chaos), seconds in which it writes no timing row."""
    m = re.search(r"telemetry\s+(\d+) records written", r.out)
    written = int(m.group(1)) if m else -1
    m = re.search(r"; telemetry dropped (\d+)$", r.out, re.M)
    dropped = int(m.group(1)) if m else -1
    (ok if written == len(r.rows) and dropped == 0 else fail)(
        f"{r.name}: log flushed at shutdown: {len(r.rows)} rows, summary {written} written, {dropped} dropped")
    # The loop's timing as telemetry: a row per second, the last one at the end matching the summary.
    timing = read_csv(r.path("ctrl.timing.csv")) if os.path.exists(r.path("ctrl.timing.csv")) else []
    m = re.search(r"^loop: (\d+) cycles", r.out, re.M)
    run_s = r.t[-1] - r.t[0] if r.t else 0.0
    (ok if timing and m and int(timing[-1]["cycles"]) == int(m.group(1)) and len(timing) >= int(run_s - stopped_s)
     else fail)(
        f"{r.name}: timing log: {len(timing)} rows over {run_s:.1f} s ({stopped_s:.1f} s stopped), last cycles "
        f"{timing[-1]['cycles'] if timing else '?'} (summary {m.group(1) if m else '?'}), wake p99 "
        f"{timing[-1]['wake_p99_us'] if timing else '?'} us")


# What the controller's heartbeat says of each supervisor state (docs/can-protocol.md, HEARTBEAT): CiA 301
# pre-operational while starting, operational while its setpoints stand, stopped once latched or stopping.
HEARTBEAT_STATE = {0: 0x7F, WAITING: 0x7F, IDLE: 0x05, TRACKING: 0x05, HOLD: 0x05, FAULT: 0x04, SHUTDOWN: 0x04}


def heartbeats_by_cycle(r, hb_id):
    """Each controller heartbeat with the row of the cycle that sent it, from the capture's order.

    A cycle polls first (the heartbeat, when due) and then writes its setpoints and its SYNC, every cycle
    from the first (zero current until armed), all on one socket: so the capture holds one SYNC per logged
    row, in order, and a heartbeat was sent by the cycle of the first SYNC after it. The capture's order is
    the kernel's, exact; its time stamps are not (this host stalls either process between a cycle's clock
    read and its send, by tens of ms under load). Returns [(capture time, state byte, row)], or None when
    the capture cannot say (a SYNC lost or a cycle that sent none): then the run is not judged."""
    cycles, why = frames_by_cycle(r.cap, len(r.t), {hb_id})
    if cycles is None:
        inconclusive(f"{r.name}: {why}: the capture cannot name each heartbeat's cycle")
        return None
    # The shutdown row's cycle (finish) writes its zeros and SYNC like any other: one SYNC per row; a
    # heartbeat after the last SYNC (finish's own poll) has no row.
    return [(tt, d[0], row) for row, (_, frames) in enumerate(cycles) for tt, _, d in frames if d]


def check_controller_heartbeat(r):
    """The controller's own heartbeat: a fixed schedule, and a state byte that is true of the cycle."""
    hb_id = 0x700 + r.sc["can"].get("controller_node_id", 0x7F)
    period = r.sc["can"]["controller_heartbeat_period_s"]
    hbs = heartbeats_by_cycle(r, hb_id)
    if hbs is None:
        return
    if len(hbs) < 10:
        fail(f"{r.name}: {len(hbs)} controller heartbeats in the run")
        return
    # Schedule: every cycle's poll compares its clock read (the row's t) with the due time, so the heartbeat
    # due at d is sent by the first cycle whose t >= d. The schedule starts at the first cycle's t (its poll
    # sends the first heartbeat) and advances a period a heartbeat, whatever cycle sent it; re-anchoring on
    # the sending cycle would add up to a cycle to every period instead, which grows without bound. A cycle
    # a period or more past the due time (a stall) sends and starts a new schedule at its own t.
    # The log's times are rounded to the microsecond and the controller compares nanoseconds: a cycle
    # within RESOLUTION of the due time may fall on either side of it (the cycles keep the schedule's
    # phase, so that happens), and then the cycle after it is as good a sender.
    resolution = 1.1e-6
    due, restarts, late_worst = r.t[0], 0, 0.0
    for n, (tt, _, j) in enumerate(hbs):
        first = bisect.bisect_left(r.t, due - resolution)
        if first >= len(r.t):
            fail(f"{r.name}: controller heartbeat {n} sent by the cycle at {r.t[j]:.4f} s, but the next was due "
                 f"at {due:.4f} s, after the last cycle")
            return
        if r.t[first] - due >= period:
            restarts += 1            # a stall: a new schedule from this cycle
            due = r.t[first]
        ambiguous = r.t[first] < due + resolution and first + 1 < len(r.t)
        if j == first + 1 and ambiguous:
            first = j
        if j != first:
            fail(f"{r.name}: controller heartbeat {n} (captured at {tt:.4f} s) was sent by the cycle at "
                 f"{r.t[j]:.4f} s (row {j}); due at {due:.4f} s, it belongs to the cycle at {r.t[first]:.4f} s "
                 f"(row {first})")
            return
        late_worst = max(late_worst, r.t[j] - due)
        due += period
    intervals = [r.t[b[2]] - r.t[a[2]] for a, b in zip(hbs, hbs[1:]) if r.t[b[2]] - r.t[a[2]] < 1.5 * period]
    mean = sum(intervals) / len(intervals)
    ok(f"{r.name}: controller heartbeat on a fixed schedule: {len(hbs)} heartbeats, each sent by the first "
       f"cycle at or after its due time (to the log's microsecond; the sending cycle named by the capture's order), {restarts} restart(s) "
       f"after a stall, mean interval between the sending cycles {mean * 1e3:.3f} ms (period "
       f"{period * 1e3:.0f} ms), the latest cycle {late_worst * 1e3:.2f} ms after its due time")
    # State byte: a cycle's poll sends what the cycle before reported (its row's state), or pre-operational
    # from the first cycle, before any report.
    wrong = []
    for tt, byte, j in hbs:
        want = HEARTBEAT_STATE[r.state[j - 1]] if j > 0 else 0x7F
        if byte != want:
            wrong.append(f"row {j} at {r.t[j]:.3f} s: 0x{byte:02x} (the row before says 0x{want:02x})")
    states = sorted({b for _, b, _ in hbs})
    (ok if not wrong else fail)(
        f"{r.name}: controller heartbeat state true of the cycle in {len(hbs) - len(wrong)} of {len(hbs)} "
        f"(bytes seen {['0x%02x' % b for b in states]})" + (f"; wrong: {wrong[:5]}" if wrong else ""))


def check_bumpless(r, k):
    # Tracking starts with the reference at the estimate (no deflection: the shaper holds it exactly; at
    # most one step of the largest speed, vmax * period, is allowed).
    e0 = abs(r.yd[k] - r.y[k])
    (ok if e0 <= r.vmax * r.period else fail)(
        f"{r.name}: bumpless start at {r.t[k]:.3f} s: |y_d - y| = {e0 * 1e6:.3f} um (bound vmax T = "
        f"{r.vmax * r.period * 1e6:.3f} um)")


def check_shutdown(r):
    k = r.first(lambda j: r.state[j] == SHUTDOWN, r.sigint_before)
    (ok if k is not None and k == len(r.rows) - 1 else fail)(
        f"{r.name}: the last logged cycle is the shutdown cycle" +
        (f" ({(r.t[k] - r.sigint_before) * 1e3:.1f} ms after SIGINT)" if k is not None else ""))
    # SIGINT went out between sigint_before and sigint_after: the first all-zero setpoint after
    # sigint_before must come within 2 cycles of sigint_after, and everything from then on stay zero.
    after = [(tt, c) for tt, c in r.sp if tt >= r.sigint_before]
    z = next((k for k, (_, c) in enumerate(after) if zero(c)), None)
    nmt_stop = [tt for tt, i, d in r.cap if i == 0x000 and len(d) >= 1 and d[0] == NMT_STOP and tt >= r.sigint_before]
    (ok if nmt_stop else fail)(f"{r.name}: NMT stop sent after SIGINT")
    if z is None:
        fail(f"{r.name}: no all-zero setpoint among the {len(after)} frames after SIGINT")
        return
    syncs = sum(1 for tt in r.syncs if r.sigint_after <= tt < after[z][0])
    (ok if syncs <= 2 else fail)(f"{r.name}: zero current {syncs} cycle(s) after SIGINT (bound 2)")
    later = after[z:]
    (ok if all(zero(c) for _, c in later) else fail)(
        f"{r.name}: all {len(later)} setpoint frame(s) from then on are zero")
    (ok if nmt_stop and nmt_stop[0] >= after[z][0] else fail)(f"{r.name}: NMT stop after the zero setpoints")
    nodes = re.findall(r"bench node (\d+): state 0x([0-9a-f]+)", r.bench_out)
    (ok if nodes and all(s == "04" for _, s in nodes) else fail)(f"{r.name}: bench: every node stopped: {nodes}")


def check_sequence(r):
    check_logs(r)
    check_controller_heartbeat(r)
    # (The first step, "ABS:0:512,KEY:288:0", is the initial state: not counted among these.)
    (t_press1, t_press2, t_press3), (t_release,) = r.step_times(DEADMAN_DOWN), r.step_times(DEADMAN_UP)
    t_stick, t_centre, t_close = r.step_times("ABS:0:768")[0], r.step_times("ABS:0:512")[0], r.step_times("close")[0]
    t_open = r.step_times("open")[0]
    print(f"operator on loop time: deadman {t_press1:.3f} s, stick {t_stick:.3f}-{t_centre:.3f} s, release "
          f"{t_release:.3f} s, deadman {t_press2:.3f} s, device gone {t_close:.3f} s, back {t_open:.3f} s, deadman "
          f"{t_press3:.3f} s, SIGINT {r.sigint_before:.3f} s")

    # The sequence of states: [waiting,] idle, tracking, hold, tracking, hold, tracking, shutdown; no fault.
    r.check_sequence_is([IDLE, TRACKING, HOLD, TRACKING, HOLD, TRACKING, SHUTDOWN])
    no_fault_since(r, 0, f"no fault latched in {len(r.rows)} cycles (joystick loss is a hold)")
    # The device came back by its path (end of stream, then opened again; while the FIFO had no writer each
    # attempt read end of stream at once and counted as well) and is connected at exit.
    m = re.search(r"joystick                evdev, (connected|[a-z ()]+), .*?, (\d+) reopens", r.out)
    (ok if m and m.group(1) == "connected" and int(m.group(2)) >= 1 else fail)(
        f"summary: the joystick opened again after the loss and connected at exit: "
        f"{m.group(0) if m else 'no joystick line with reopens'}")
    k_track = r.transition("deadman pressed", t_press1, TRACKING)
    k_hold = r.transition("deadman released", t_release, HOLD)
    k_track2 = r.transition("deadman pressed again", t_press2, TRACKING)
    k_lost = r.transition("joystick gone", t_close, HOLD)
    # Plugged in again at t_open, opened again within reopen_period_s (+ a stall) and read from then on: the
    # press a second later arms within a period and the largest cycle gap, bumpless from hold.
    k_back = r.transition("deadman pressed on the re-plugged device", t_press3, TRACKING)
    (ok if k_lost is None or k_back is None or all(r.state[k] == HOLD for k in range(k_lost, k_back)) else fail)(
        "device gone to re-plugged and pressed: held throughout")
    check_shutdown(r)
    if None in (k_track, k_hold, k_track2, k_lost, k_back):
        done()
    check_bumpless(r, k_track)
    period, vmax, yd, t = r.period, r.vmax, r.yd, r.t

    # The stick moves the reference: the shaper integrates deflection x vmax per cycle of its nominal
    # period (cycles lost to a stall do not move it) through a filter of unit DC gain, so once settled the
    # displacement is DEFLECTION x vmax x period x (tracking cycles that read the deflection), measured at
    # the end of the hold. Tolerance: two cycles at the edges of the window.
    n_defl = sum(1 for k in range(k_track, k_hold) if t_stick - SLACK <= t[k] <= t_centre + SLACK)
    moved = yd[k_track2 - 1] - yd[k_track]
    want_moved = DEFLECTION * vmax * period * n_defl
    tol = 2 * DEFLECTION * vmax * period
    (ok if abs(moved - want_moved) <= tol else fail)(
        f"stick: reference moved {moved * 1e6:.1f} um over {n_defl} cycles, expected {want_moved * 1e6:.1f} +- "
        f"{tol * 1e6:.1f} um (deflection {DEFLECTION:.4f} x {vmax * 1e3:g} mm/s)")
    (ok if moved > 0 else fail)("stick: positive deflection moved the reference in +x")

    # Hold: what is left of the stop after the stick was centred. The shaper is a critically damped filter
    # (wn = e a_max / (2 v_max), control/reference_shaper.cpp) that was at v0 = DEFLECTION vmax with no
    # acceleration; with v_t = 0 its velocity is v0 (1 + wn t) exp(-wn t), whose integral from shaper time
    # t on is v0 (2/wn + t) exp(-wn t). Shaper time runs one nominal period per cycle, so t counts the
    # cycles from the centring to the release. Margin: 10 % and 0.1 um (the log's rounding).
    wn = math.e * r.sc["limits"]["max_accel_mps2"] / (2.0 * vmax)
    v0 = DEFLECTION * vmax

    def remainder(k_from):
        # What is left to travel from row k_from on, in shaper time (cycles since the centring).
        ts = sum(1 for k in range(k_track, k_from) if t[k] > t_centre + SLACK) * period
        return 1.1 * v0 * (2.0 / wn + ts) * math.exp(-wn * ts) + 1e-7, ts / period

    bound, cycles = remainder(k_hold)
    drift = max(abs(yd[k] - yd[k_hold]) for k in range(k_hold, k_track2))
    (ok if drift <= bound else fail)(
        f"hold: reference moved {drift * 1e6:.3f} um after the release (bound {bound * 1e6:.3f} um: the stop's "
        f"remainder after {cycles:.0f} cycles)")
    # It comes to rest: over the hold's last 0.2 s it moves no more than the remainder from there on.
    k_tail = next(k for k in range(k_hold, k_track2) if t[k] >= t[k_track2] - 0.2)
    tail = yd[k_tail:k_track2]
    spread = max(tail) - min(tail)
    bound, cycles = remainder(k_tail)
    (ok if spread <= bound else fail)(
        f"hold: at rest: {spread * 1e9:.1f} nm over the last 0.2 s (bound {bound * 1e9:.1f} nm, the remainder "
        f"after {cycles:.0f} cycles)")

    # From the capture: zero current while idle and sent every cycle (the drivers' watchdogs stay fed),
    # current while held, and while held after the device went away.
    idle_sp = [c for tt, c in r.sp if tt < t[k_track] - SLACK]
    (ok if idle_sp and all(zero(c) for c in idle_sp) else fail)(f"idle: {len(idle_sp)} setpoint frames before arming, all zero")
    syncs_idle = sum(1 for tt in r.syncs if tt < t[k_track])
    cycles_idle = sum(1 for k in range(k_track) if r.state[k] in (WAITING, IDLE))
    (ok if syncs_idle >= cycles_idle - 2 else fail)(
        f"idle: zero setpoints sent every cycle ({syncs_idle} SYNCs for {cycles_idle} idle cycles)")
    hold_sp = [c for tt, c in r.sp if t[k_hold] < tt < t[k_track2]]
    lost_sp = [c for tt, c in r.sp if t[k_lost] < tt < t[k_back]]
    (ok if any(not zero(c) for c in hold_sp) else fail)(f"hold: current commanded while held ({len(hold_sp)} setpoint frames)")
    (ok if any(not zero(c) for c in lost_sp) else fail)(
        f"joystick gone: still held with current ({len(lost_sp)} setpoint frames)")
    latched = re.findall(r"bench node (\d+): state 0x[0-9a-f]+ latched (\d)", r.bench_out)
    (ok if latched and all(x == "0" for _, x in latched) else fail)(
        f"bench: no node latched by its watchdog during the run: {latched}")
    done()


def check_event_log(r, name, k_fault, t_reset_held, t_release):
    """The run's event log (--event-log, docs/event-log.md), read with Python's sqlite3: the fault with the
    node that fell silent at the CSV's loop time of the fault, the reset with the deadman held refused
    (code 2) and the one after the release accepted (code 0), the state changes the CSV shows, the stop with
    the run's exit status."""
    db = sqlite3.connect(os.path.join(r.work, name + ".ctrl.db"))
    rows = db.execute("SELECT seq, t_ns, kind, subject, node, code FROM events ORDER BY seq").fetchall()
    ok_ = db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    db.close()
    (ok if ok_ and [x[0] for x in rows] == list(range(1, len(rows) + 1)) else fail)(
        f"event log: integrity ok, seq 1..{len(rows)} without gaps")
    faults = [x for x in rows if x[2] == "fault"]
    # The CSV's t_s is the same loop time, printed to the microsecond.
    hb = [x for x in faults if x[3] == "driver-heartbeat" and x[4] in r.sc["can"]["node_ids"]]
    (ok if hb and abs(hb[0][1] * 1e-9 - r.t[k_fault]) < 1e-6 else fail)(
        f"event log: driver-heartbeat fault of node {hb[0][4] if hb else None} at "
        f"{hb[0][1] * 1e-9 if hb else math.nan:.6f} s, the CSV's fault at {r.t[k_fault]:.6f} s")
    resets = [x for x in rows if x[2] == "reset"]
    codes = [x[5] for x in resets]
    (ok if codes == [2, 0] and t_reset_held - SLACK <= resets[0][1] * 1e-9 < t_release else fail)(
        f"event log: resets {[(x[3], x[5], round(x[1] * 1e-9, 3)) for x in resets]}: the one with the deadman held "
        f"refused (2), the one after the release accepted (0)")
    states = [x[3] for x in rows if x[2] == "state"]
    expected = ["idle", "tracking", "fault", "waiting-for-drivers", "idle", "tracking", "shutdown"]
    (ok if states[-len(expected):] == expected and states[:-len(expected)] in ([], ["waiting-for-drivers"]) else fail)(
        f"event log: states {states}")
    last = rows[-1] if rows else None
    (ok if last and last[2] == "stop" and last[3] == "faulted" and last[5] == 5 else fail)(
        f"event log: the stop row {last}")


def check_reset(r, silent_s):
    check_logs(r)
    check_controller_heartbeat(r)
    sc = r.sc
    (t_press1, t_press2), (t_release,) = r.step_times(DEADMAN_DOWN), r.step_times(DEADMAN_UP)
    t_reset_held, t_reset = r.step_times(RESET_DOWN)
    # The bench's silence starts at bench time silent_s (its --bus-off).
    t_silent = r.bench_to_loop(silent_s)
    print(f"operator on loop time: deadman {t_press1:.3f} s, bench silent {t_silent:.3f} s, reset (deadman held) "
          f"{t_reset_held:.3f} s, release {t_release:.3f} s, reset {t_reset:.3f} s, deadman {t_press2:.3f} s, "
          f"SIGINT {r.sigint_before:.3f} s")
    r.check_sequence_is([IDLE, TRACKING, FAULT, WAITING, IDLE, TRACKING, SHUTDOWN])
    k_track = r.transition("deadman pressed", t_press1, TRACKING)
    k_fault = r.first(lambda j: r.state[j] == FAULT, 0.0)
    if k_track is None or k_fault is None:
        fail("no tracking, or no fault: nothing to reset")
        done()
    # Detection: heartbeat_timeout_factor heartbeat periods after the newest heartbeat of the first node to
    # fall silent (from the capture). The controller stamps a heartbeat with the time of the first cycle
    # that reads it (at most the gap between the cycles around its arrival later) and latches in the first
    # cycle after that stamp + the timeout (at most the largest cycle gap before the fault later). The
    # silence is the bench's (from bench time 4.0 s), or a longer stall of the bench.
    hb = sc["can"]["heartbeat_period_s"]
    timeout = hb * sc["can"].get("heartbeat_timeout_factor", 3.0)
    last_hb = []
    for node in sc["can"]["node_ids"]:
        ts = [tt for tt, i, _ in r.cap if i == 0x700 + node and tt < r.t[k_fault]]
        last_hb.append(ts[-1] if ts else -1e9)
    newest = min(last_hb)
    due = newest + timeout
    around = ([x for x in r.t if x < newest][-1:], [x for x in r.t if x >= newest][:1])
    stamp_delay = around[1][0] - around[0][0] if all(around) else r.period
    bound = stamp_delay + r.gap_before(k_fault)
    # Early by at most the start of the cycle before the heartbeat: one that read the clock before it came
    # and the bus after, and so stamped it with the earlier time.
    early = (around[0][0] - newest if around[0] else 0.0) - SLACK
    dt = r.t[k_fault] - due
    (ok if r.faults[k_fault] & fault_bits.HEARTBEAT and early <= dt <= bound else fail)(
        f"fault 0x{r.faults[k_fault]:x} (heartbeat) {dt * 1e3:.1f} ms after the newest heartbeat + the timeout "
        f"{timeout * 1e3:.0f} ms (bound {bound * 1e3:.1f} ms: the cycle gap around that heartbeat, "
        f"{stamp_delay * 1e3:.1f} ms, + the largest cycle gap before the fault); bench silent from "
        f"{t_silent:.3f} s, fault at {r.t[k_fault]:.3f} s")
    (ok if r.t[k_fault] < t_reset_held - SLACK else fail)("the fault was latched before the first reset")
    check_event_log(r, "reset", k_fault, t_reset_held, t_release)
    # Zero current from the fault on: in the log at once, on the bus within 2 cycles, until re-armed.
    k_rearm = r.first(lambda j: r.state[j] == TRACKING, t_press2)
    end = r.t[k_rearm] if k_rearm is not None else r.t[-1]
    nonzero = [r.t[k] for k in range(k_fault, len(r.rows)) if r.t[k] < end and any(x != 0.0 for x in r.current[k])]
    (ok if not nonzero else fail)(f"log: zero current in every cycle from the fault to the re-arm ({len(nonzero)} not)")
    z = next((tt for tt, c in r.sp if tt >= r.t[k_fault] - SLACK and zero(c)), None)
    syncs = sum(1 for tt in r.syncs if z is not None and r.t[k_fault] <= tt < z)
    (ok if z is not None and syncs <= 2 else fail)(f"bus: zero current {syncs} cycle(s) after the fault (bound 2)")
    late = [tt for tt, c in r.sp if z is not None and z <= tt < end - SLACK and not zero(c)]
    (ok if not late else fail)(f"bus: every setpoint zero from then to the re-arm ({len(late)} not)")
    # A reset with the deadman held is refused: still in fault until the deadman is released.
    refused = [r.state[k] for k in range(len(r.rows)) if t_reset_held - SLACK <= r.t[k] < t_release]
    (ok if refused and all(s == FAULT for s in refused) else fail)(
        f"reset with the deadman held: refused ({len(refused)} cycles, states {sorted(set(refused))})")
    check_reset_restarts(r, t_reset, t_press2)
    check_shutdown(r)
    done()


def check_reset_restarts(r, t_reset, t_press2):
    """An accepted operator reset at t_reset: faults cleared, the drivers restarted (NMT reset, their
    boot-up, NMT start before idle), and the deadman at t_press2 arms again, bumpless, with current."""
    sc = r.sc
    # Released, the reset clears the fault and restarts the drivers: NMT reset, their boot-up, NMT start.
    # The button is an edge: a cycle must have read it down. The player writes the release 0.1 s after
    # the press; a stall over both makes one read see both frames, and no press at all.
    t_reset_up = min((x for x in r.step_times(RESET_UP) if x > t_reset), default=math.inf)
    if not any(t_reset + SLACK < x < t_reset_up - SLACK for x in r.t):
        inconclusive(f"reset: no cycle between the press ({t_reset:.3f} s) and the release ({t_reset_up:.3f} s)")
        return
    k_wait = r.transition("reset", t_reset, WAITING)
    if k_wait is None:
        return
    no_fault_since(r, k_wait, "faults cleared by the reset and none since")
    nmt = [(tt, d[0]) for tt, i, d in r.cap if i == 0x000 and len(d) >= 2 and tt >= t_reset - SLACK]
    t_nmt_reset = next((tt for tt, cmd in nmt if cmd == NMT_RESET), None)
    (ok if t_nmt_reset is not None else fail)("NMT reset sent after the operator's reset")
    if t_nmt_reset is None:
        return
    k_idle = r.first(lambda j: r.state[j] == IDLE, r.t[k_wait])
    for node in sc["can"]["node_ids"]:
        boot = next((tt for tt, i, d in r.cap if i == 0x700 + node and tt > t_nmt_reset and d and d[0] == 0x00), None)
        start = next((tt for tt, cmd in nmt if cmd == NMT_START and boot is not None and tt > boot), None)
        (ok if boot is not None and start is not None and k_idle is not None and start <= r.t[k_idle] + SLACK else fail)(
            f"node {node}: boot-up {((boot or 0) - t_nmt_reset) * 1e3:.0f} ms after the NMT reset, NMT start "
            f"{((start or 0) - (boot or 0)) * 1e3:.0f} ms after that, before idle")
    k_track2 = r.transition("deadman pressed after the reset", t_press2, TRACKING)
    if k_track2 is None:
        return
    check_bumpless(r, k_track2)
    rearmed = [c for tt, c in r.sp if r.t[k_track2] < tt < r.sigint_before]
    (ok if any(not zero(c) for c in rearmed) else fail)(f"re-armed: current commanded again ({len(rearmed)} frames)")

