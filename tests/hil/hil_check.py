#!/usr/bin/python3
"""Judges the outputs of one host-in-the-loop run (tests/hil/hil_test.sh).

  hil_check.py tracking  WORK NAME SIM_CSV
  hil_check.py dbc       WORK NAME DBC_FILE
  hil_check.py kill      WORK NAME SCENARIO
  hil_check.py heartbeat WORK NAME SCENARIO NODE
  hil_check.py faults    WORK NAME SIM_CSV
  hil_check.py bench_faults WORK SCENARIO
  hil_check.py supervisor_faults WORK SCENARIO T SHIFT_M BURST_S NODE
  hil_check.py bad_input WORK

WORK/NAME.dump is the candump -L capture, NAME.ctrl.csv / NAME.ctrl.out the controller's log and summary,
NAME.truth.csv / NAME.bench.out the bench's truth and counters. Bounds are derived from the scenario's
numbers; each check prints what it measured.

Clocks: the capture is stamped on CLOCK_REALTIME, the controller's CSV (t_s) is loop time from its epoch on
CLOCK_MONOTONIC, and the bench's times (its options, the truth's t_s) count from its own epoch on
CLOCK_MONOTONIC. The controller's summary prints its epoch on both clocks and the bench prints its own,
which puts all three on one axis (class Run).
"""
import bisect
import csv
import math
import os
import re
import sys
import tomllib
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'drivers', 'tests'))
from e2e_reference import e2e_ok  # noqa: E402

TRACKING = "3"        # SupervisorState::kTracking in the CSV's state column
# firmware/supervisor.hpp FaultBits, with the names describe_faults() prints in the summary.
FAULT_BIT_HEARTBEAT = 1 << 1
FAULT_BIT_BUS = 1 << 2
FAULT_BIT_ESTIMATOR = 1 << 3
FAULT_BIT_POSITION_STALE = 1 << 5
FAULT_BIT_POSITION_NON_FINITE = 1 << 6
FAULT_BIT_POSITION_OUTSIDE = 1 << 7
FAULT_BIT_E2E = 1 << 8
FAULT_BIT_NOT_OPERATIONAL = 1 << 10
FAULT_NAMES = {FAULT_BIT_HEARTBEAT: "driver-heartbeat", FAULT_BIT_POSITION_NON_FINITE: "position-non-finite",
               FAULT_BIT_POSITION_OUTSIDE: "position-outside-workspace", FAULT_BIT_E2E: "e2e",
               FAULT_BIT_NOT_OPERATIONAL: "driver-not-operational"}
NMT_PRE_OPERATIONAL = 0x7F   # heartbeat state byte (docs/can-protocol.md)
SYNC_ID = 0x080
BENCH_TICK_S = 1e-3   # the bench's node/plant/tracker tick (bench/main.cpp kTickNs)
BENCH_STALL_S = 5e-3  # a tick later than this is the bench's own stall, forgiven to its watchdogs (kStallNs)
# [supervisor] defaults (firmware/supervisor_config.hpp) where the scenario leaves them out.
E2E_FAULT_COUNT_DEFAULT = 10
E2E_WINDOW_S_DEFAULT = 1.0

failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL:", msg)


def ok(msg):
    print("ok:", msg)


# A run that a stall of this host made impossible to judge (a precondition that scheduling alone broke,
# shown from the run's own logs) is not judged at all: exit INCONCLUSIVE, and hil_test.sh runs the case
# again (a few times, then it fails). Its other results are printed but may be the stall's consequences.
INCONCLUSIVE = 77
inconclusive_reasons = []


def inconclusive(msg):
    inconclusive_reasons.append(msg)
    print("INCONCLUSIVE (host stall):", msg)


def done():
    if inconclusive_reasons:
        print(f"run not judged: {len(inconclusive_reasons)} precondition(s) broken by a stall of this host "
              f"({len(failures)} check(s) failed with them)")
        sys.exit(INCONCLUSIVE)
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all checks passed")
    sys.exit(0)


# ---- inputs -----------------------------------------------------------------------------------------

def read_dump(path):
    """[(t_s, id, bytes)] from a candump -L log."""
    frames = []
    pat = re.compile(r"^\((\d+\.\d+)\)\s+\S+\s+([0-9A-Fa-f]+)#(#?)([0-9A-Fa-f]*)")
    for line in open(path):
        m = pat.match(line)
        if not m:
            continue
        data = m.group(4)
        if m.group(3):  # FD: "##<flags><data>"
            data = data[1:]
        frames.append((float(m.group(1)), int(m.group(2), 16), bytes.fromhex(data)))
    return frames


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def summary_value(path, prefix):
    for line in open(path):
        if line.startswith(prefix):
            return line[len(prefix):].strip()
    return None


def scenario(path):
    """The scenario's [can] and [loop] numbers, following include = ..."""
    with open(path, "rb") as f:
        t = tomllib.load(f)
    base = {}
    if "include" in t:
        base = scenario(os.path.join(os.path.dirname(path), t["include"]))
    for k, v in t.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            base[k].update(v)
        else:
            base[k] = v
    return base


def s12(raw):
    return raw - 4096 if raw & 0x800 else raw


def setpoint_counts(payload):
    v = int.from_bytes(payload[:6], "little")
    return [s12((v >> (12 * k)) & 0xFFF) for k in range(4)]


# The tracking comparison: the true error over the bus against the in-process simulation of the same
# scenario, over the cycles that a stalled host left undisturbed.
#
# Inside User-Mode Linux (one virtual CPU for the controller, the bench and candump) on a shared host,
# either process is at times left unscheduled for tens to hundreds of milliseconds. While the loop is
# stalled its current is held and the reference, which advances once per executed cycle, stands still;
# the robot (drag time constant 1/|a1| = 6.5 ms) follows the blood and the held gradient. Over a gap g
# (beyond the one period or bench tick that is no stall) the error grows by at most
#     E(g) = v_max g + 1/2 a_f g^2
# with v_max the reference's speed limit and a_f the largest flow acceleration (eq. 29, v_f = v0 (1 +
# 1.15 sin 2 pi t): |dv_f/dt| <= 1.15 2 pi v0). The closed loop removes it no slower than its slowest pole
# sigma, so it is below the in-process RMS e_ref after ln(E / e_ref) / sigma. Those cycles measure the host,
# not the product, and are left out; so is each run's start transient, 4 / sigma after arming in both runs
# (the bench starts before the controller, so at acquisition the robot already moves with the blood, where
# in process it starts at rest).
#
# What remains differs from the simulation by the setpoints reaching the coils one SYNC later plus the
# coils' L/R = 1 ms, against instant currents in process: measured ratios 1.1-1.6 on the 2-core machine.
# The bound 3 catches what a regression does (a wrong sign, a wrong scale, a lost axis or a broken
# estimator give errors of millimetres, 100x) without reading scheduling noise as one.
TRACKING_FACTOR = 3.0
# With fewer undisturbed cycles than this the host was too loaded to judge: 0.5 s at the HIL scenario's
# 200 Hz, over three time constants of the slowest pole (1/sigma = 142 ms), so that the RMS covers the
# closed loop's own response and not one moment of it.
TRACKING_MIN_CYCLES = 100
EQ29_ACCEL_PER_MEAN = 1.15 * 2 * math.pi   # [1/s] largest |dv_f/dt| of eq. 29 per unit of its mean v0
NUMBER = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def tracking_physics(ctrl_out):
    """(v_max, a_f, sigma, period): the reference's speed limit and the slowest closed-loop pole as the
    controller printed them, the flow acceleration and loop period of the scenario it names (read from
    beside ctrl_out when that is a copy of the run's outputs, whose scenario variant was in the work dir)."""
    v_max = float(re.match(NUMBER, summary_value(ctrl_out, "reference limits")).group(0))
    # "-16.478+17.214i 1/s, -16.478-17.214i 1/s, -7.044+0i 1/s"
    poles = re.findall(rf"({NUMBER})[-+]\d+(?:\.\d+)?(?:e[-+]?\d+)?i", summary_value(ctrl_out, "closed-loop poles"))
    sigma = min(-float(re_part) for re_part in poles)
    sc = run_scenario(ctrl_out)
    flow = sc["sim"]["flow"]
    if flow.get("profile") != "eq29":
        sys.exit(f"hil_check: the tracking bound is derived for the eq. 29 flow, not {flow.get('profile')!r}")
    return v_max, EQ29_ACCEL_PER_MEAN * flow["mean_mps"], sigma, 1.0 / sc["loop"]["rate_hz"]


def stall_windows(run, v_max, a_f, sigma, period, e_ref):
    """Loop-time intervals [start of the gap, end of its recovery] of every gap of either process whose
    error E(g) exceeds e_ref, with the largest gap and the count."""
    ts = [float(r["t_s"]) for r in run.rows]
    windows, largest = [], 0.0
    for times, step in ((ts, period), (run.bench_ticks, BENCH_TICK_S)):
        for a, b in zip(times, times[1:]):
            g = b - a - step
            largest = max(largest, g)
            e = v_max * g + 0.5 * a_f * g * g
            if g > 0 and e > e_ref:
                windows.append((a, b + math.log(e / e_ref) / sigma))
    return windows, largest


def bus_errors(run, skip):
    """y_d (controller log) - true y (bench truth, interpolated to the cycle's time) for each tracking
    cycle for which skip(t) is false."""
    tt = [int(r["t_mono_ns"]) for r in run.truth]
    ty = [float(r["y0_m"]) for r in run.truth]
    err = []
    for r in run.rows:
        t = float(r["t_s"])
        if r["state"] != TRACKING or skip(t):
            continue
        ta = run.mono_epoch_ns + t * 1e9
        i = bisect.bisect_left(tt, ta)
        if 0 < i < len(tt):
            y = ty[i - 1] + (ty[i] - ty[i - 1]) * (ta - tt[i - 1]) / (tt[i] - tt[i - 1])
            err.append(float(r["yd0_m"]) - y)
    return err


def rms(err):
    return math.sqrt(sum(e * e for e in err) / len(err)) if err else float("inf")


def first_tracking(rows):
    return next((float(r["t_s"]) for r in rows if r["state"] == TRACKING), None)


def check_tracking(work, name, sim_csv):
    run = Run(work, name)
    v_max, a_f, sigma, period = tracking_physics(run.ctrl_out)
    settle = 4.0 / sigma
    sim = read_csv(sim_csv)
    sim_arm, bus_arm = first_tracking(sim), first_tracking(run.rows)
    if bus_arm is None:
        fail("the controller never tracked over the bus")
        return
    ref_err = [float(r["yd0_m"]) - float(r["y0_m"]) for r in sim
               if r["state"] == TRACKING and float(r["t_s"]) > sim_arm + settle]
    e_ref = rms(ref_err)
    windows, largest = stall_windows(run, v_max, a_f, sigma, period, e_ref)
    windows.append((bus_arm, bus_arm + settle))
    err = bus_errors(run, lambda t: any(a <= t <= b for a, b in windows))
    everything = bus_errors(run, lambda t: False)
    e_bus = rms(err)
    print(f"bounds from the run: v_max {v_max * 1e3:.3g} mm/s, flow acceleration {a_f * 1e3:.3g} mm/s^2, "
          f"slowest pole {sigma:.3g} 1/s (start transient {settle * 1e3:.0f} ms)")
    print(f"stalls: {len(windows) - 1} gap(s) of either process with E(g) > {e_ref * 1e6:.1f} um, largest gap "
          f"{largest * 1e3:.1f} ms; all tracking cycles: RMS {rms(everything) * 1e6:.2f} um ({len(everything)})")
    print(f"true RMS tracking error over the bus {e_bus * 1e6:.2f} um ({len(err)} undisturbed cycles), in "
          f"process {e_ref * 1e6:.2f} um ({len(ref_err)} cycles), ratio {e_bus / e_ref:.2f}, bound {TRACKING_FACTOR}")
    if len(err) < TRACKING_MIN_CYCLES:
        inconclusive(f"only {len(err)} undisturbed tracking cycles over the bus (need {TRACKING_MIN_CYCLES}): the "
                     f"host stalled the run {len(windows) - 1} times, at most {largest * 1e3:.0f} ms")
    elif e_bus <= TRACKING_FACTOR * e_ref:
        ok(f"bus accuracy within {TRACKING_FACTOR}x of the in-process simulation")
    else:
        fail(f"bus RMS {e_bus * 1e6:.2f} um > {TRACKING_FACTOR} x {e_ref * 1e6:.2f} um")


def explain_fault(work, name):
    """Where the first fault of the controller's log came from in time, with the largest gap between its
    cycles just before: a stalled host shows as a gap of many periods."""
    rows = read_csv(os.path.join(work, name + ".ctrl.csv"))
    for k, r in enumerate(rows):
        if r["faults"] != "0":
            ts = [float(x["t_s"]) for x in rows[max(0, k - 200):k + 1]]
            gap = max((b - a for a, b in zip(ts, ts[1:])), default=0.0)
            print(f"  first fault 0x{int(r['faults']):x} at t = {r['t_s']} s (cycle {k}); largest gap between "
                  f"the 200 cycles before it: {gap * 1e3:.1f} ms")
            return


def latched_faults(work, name):
    v = summary_value(os.path.join(work, name + ".ctrl.out"), "faults latched")
    return int(v.split()[0], 16) if v else None


def run_scenario(ctrl_out):
    """The scenario the controller ran, by the path its summary names (read from beside ctrl_out when that is
    a copy of the run's outputs, whose scenario variant was in the work dir)."""
    path = summary_value(ctrl_out, "configuration").split(" - ")[0]
    if not os.path.exists(path):
        path = os.path.join(os.path.dirname(ctrl_out), os.path.basename(path))
    return scenario(path)


def unexpected_fault(run, bits, t, msg):
    """A fault that nothing injected: a failure, unless a freeze of this host explains it (inconclusive)."""
    why = run.stall_explains(bits, t, run_scenario(run.ctrl_out))
    if why:
        inconclusive(f"{msg}: {why}")
    else:
        fail(msg)
        explain_fault(os.path.dirname(run.ctrl_out), run.name)


def no_fault_since(run, k0, what):
    """No logged cycle from row k0 on holds a fault, or a freeze of this host explains the first that does."""
    k = next((j for j in range(k0, len(run.rows)) if run.rows[j]["faults"] != "0"), None)
    if k is None:
        ok(what)
        return
    bits, t = int(run.rows[k]["faults"]), float(run.rows[k]["t_s"])
    unexpected_fault(run, bits, t, f"fault 0x{bits:x} at {t:.3f} s ({what})")


def check_no_fault(work, name, what):
    """Nothing latched in the run (the summary), or a freeze of this host explains the first fault."""
    f = latched_faults(work, name)
    if f == 0:
        ok(f"no fault latched: {what}")
    elif f is None:
        fail("no summary from the controller")
    else:
        run = Run(work, name)
        if any(r["faults"] != "0" for r in run.rows):
            no_fault_since(run, 0, f"faults latched 0x{f:x}, {what}")
        else:
            unexpected_fault(run, f, float(run.rows[-1]["t_s"]), f"faults latched 0x{f:x} ({what})")


# ---- cases ------------------------------------------------------------------------------------------

def case_tracking(work, name, sim_csv):
    check_tracking(work, name, sim_csv)
    check_no_fault(work, name, "tracking only")
    done()


def case_dbc(work, name, dbc_path):
    import canmatrix
    import canmatrix.formats
    db = canmatrix.formats.loadp_flat(dbc_path)
    frames = read_dump(os.path.join(work, name + ".dump"))
    if len(frames) < 1000:
        fail(f"only {len(frames)} frames captured")
    kinds, bad = {}, 0
    for t, can_id, data in frames:
        fr = db.frame_by_id(canmatrix.ArbitrationId(id=can_id, extended=False))
        if fr is None:
            bad += 1
            if bad <= 5:
                fail(f"0x{can_id:03X} at {t:.6f}: not in the DBC")
            continue
        if len(data) != fr.size:
            bad += 1
            if bad <= 5:
                fail(f"{fr.name} at {t:.6f}: {len(data)} bytes, DBC says {fr.size}")
            continue
        try:
            sig = fr.decode(data)
        except Exception as e:  # noqa: BLE001 - report any decoder complaint
            bad += 1
            fail(f"{fr.name} at {t:.6f}: DBC decode failed: {e}")
            continue
        if "E2E_CRC" in sig and not e2e_ok(can_id, data):
            bad += 1
            if bad <= 5:
                fail(f"{fr.name} at {t:.6f}: E2E CRC 0x{data[-1]:02X} does not match")
            continue
        kinds[fr.name] = kinds.get(fr.name, 0) + 1
    print("frames by message:", ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
    for need in ("SYNC", "NMT"):
        if not any(k.startswith(need) for k in kinds):
            fail(f"no {need} frame captured")
    for prefix in ("SETPOINT", "HEARTBEAT", "STATUS"):
        if not any(k.startswith(prefix) for k in kinds):
            fail(f"no {prefix} frame captured")
    if bad == 0:
        ok(f"all {len(frames)} captured frames decode with the DBC and pass their E2E check")
    done()


def case_kill(work, name, scenario_path):
    sc = scenario(scenario_path)
    can, rate = sc["can"], sc["loop"]["rate_hz"]
    period = 1.0 / rate
    watchdog = can["watchdog_cycles"] * period
    status_period = can["status_period_s"]
    frames = read_dump(os.path.join(work, name + ".dump"))
    syncs = [t for t, i, _ in frames if i == 0x080]
    if not syncs:
        fail("no SYNC captured")
        done()
    last_sync = syncs[-1]
    # Coil current decays with tau = L/R from at most the current limit to below half a count.
    bench = sc["can"].get("bench", {})
    tau = max(l / r for l, r in zip(bench.get("coil_inductance_h", [1e-3]), bench.get("coil_resistance_ohm", [1.0])))
    limit = max(sc["coils"]["current_limit_a"])
    scale = can.get("current_scale_a_per_count", 0.01)
    decay = tau * math.log(limit / (0.5 * scale))
    # The bench forgives its own stalls to the watchdog (its firmware would not have stalled), so each
    # stall of the bench after the last SYNC delays the expiry by its length, and one that held the last
    # SYNC in the queue delays its application by at most its length. The stalls are the gaps between the
    # bench's ticks in its truth log (one row per tick), put on the capture's clock by the bench's two
    # epochs. On top: the tick that read the last SYNC, the expiring tick and the send after it may each be
    # up to BENCH_STALL_S late without counting as a stall, and the watchdog is checked once a tick.
    bench_out = open(os.path.join(work, name + ".bench.out")).read()
    m = re.search(r"epoch (\d+) ns CLOCK_MONOTONIC, (\d+) ns CLOCK_REALTIME", bench_out)
    mono_to_rt = (int(m.group(2)) - int(m.group(1))) * 1e-9
    ticks = [int(r["t_mono_ns"]) * 1e-9 + mono_to_rt for r in read_csv(os.path.join(work, name + ".truth.csv"))]
    stalls = [(a, b) for a, b in zip(ticks, ticks[1:]) if b - a - BENCH_TICK_S > BENCH_STALL_S]
    # Stalls up to the latest instant the EMCY may come (a fixed point: each stall found moves it on).
    unforgiven = 3 * BENCH_STALL_S + BENCH_TICK_S
    horizon = last_sync + watchdog + unforgiven
    while True:
        stalled = sum(b - a for a, b in stalls if a < horizon + decay + status_period and b > last_sync)
        grown = last_sync + watchdog + stalled + unforgiven
        if grown <= horizon:
            break
        horizon = grown
    allowance = stalled + unforgiven
    emcy_bound = watchdog + allowance
    status_bound = watchdog + decay + status_period + allowance
    # Precondition: the drivers were operational (heartbeat state 0x05) when the controller died; a
    # controller already in its safe state has stopped them (NMT stop), and no watchdog is involved.
    for node in can["node_ids"]:
        states = [d[0] for t, i, d in frames if i == 0x700 + node and t <= last_sync and len(d) == 5]
        if not states or states[-1] != 0x05:
            fail(f"node {node} was not operational before the kill (state {states[-1] if states else None})")
            explain_fault(work, name)
    print(f"last SYNC at {last_sync:.6f}; watchdog {watchdog * 1e3:.1f} ms, status period {status_period * 1e3:.0f} "
          f"ms, decay to < 0.5 count {decay * 1e3:.1f} ms, scheduling allowance {allowance * 1e3:.1f} ms (the "
          f"bench's stalls from the last SYNC on, {stalled * 1e3:.1f} ms, + 3 x {BENCH_STALL_S * 1e3:.0f} ms of "
          f"unforgiven lateness + a tick)")
    for node in can["node_ids"]:
        emcy = [(t, d) for t, i, d in frames if i == 0x080 + node and t > last_sync and len(d) == 8
                and int.from_bytes(d[0:2], "little") == 0xFF02]
        zero = [(t, d) for t, i, d in frames if i == 0x280 + node and t > last_sync and len(d) == 8
                and abs(int.from_bytes(d[0:2], "little", signed=True)) == 0
                and int.from_bytes(d[3:5], "little") & (1 << 8)]
        if not emcy:
            fail(f"node {node}: no watchdog EMCY (0xFF02) after the last SYNC")
        else:
            dt = emcy[0][0] - last_sync
            (ok if dt <= emcy_bound else fail)(
                f"node {node}: watchdog EMCY {dt * 1e3:.1f} ms after the last SYNC (bound {emcy_bound * 1e3:.1f} ms)")
        if not zero:
            fail(f"node {node}: no status with zero current and 'de-energized' after the last SYNC")
        else:
            dt = zero[0][0] - last_sync
            (ok if dt <= status_bound else fail)(
                f"node {node}: status shows 0 A, de-energized, {dt * 1e3:.1f} ms after the last SYNC "
                f"(bound {status_bound * 1e3:.1f} ms)")
    bench_out = open(os.path.join(work, name + ".bench.out")).read()
    exp = len(re.findall(r"latched 1", bench_out))
    (ok if exp == len(can["node_ids"]) else fail)(f"{exp} of {len(can['node_ids'])} nodes latched at bench exit")
    done()


def case_heartbeat(work, name, scenario_path, node):
    sc = scenario(scenario_path)
    can = sc["can"]
    timeout = can["heartbeat_period_s"] * can.get("heartbeat_timeout_factor", 3.0)
    frames = read_dump(os.path.join(work, name + ".dump"))
    hbs = [t for t, i, _ in frames if i == 0x700 + node]
    if not hbs:
        fail(f"no heartbeat of node {node}")
        done()
    # The controller stamps a heartbeat with the start of the first cycle that reads it: a stall around the
    # newest one delays the stamp, and the timeout runs from there. Its deadline on the capture's clock.
    run = Run(work, name)
    t_hb = run.capture_to_loop(hbs[-1])
    stamp = next((float(r["t_s"]) for r in run.rows if float(r["t_s"]) >= t_hb), t_hb)
    deadline = run.loop_to_capture(stamp + timeout)
    zeros = [t for t, i, d in frames if 0x201 <= i <= 0x204 and t > deadline and len(d) == 8
             and all(c == 0 for c in setpoint_counts(d))]
    nonzero_before = [t for t, i, d in frames if 0x201 <= i <= 0x204 and hbs[-1] - 1.0 < t < hbs[-1] and len(d) == 8
                      and any(c != 0 for c in setpoint_counts(d))]
    if not nonzero_before:
        fail("the controller was not commanding current before the heartbeat stopped (nothing to test)")
        explain_fault(work, name)
    if not zeros:
        fail("no all-zero setpoint after the heartbeat timeout")
        done()
    cycles = sum(1 for t, i, _ in frames if i == 0x080 and deadline < t < zeros[0])
    print(f"node {node}: last heartbeat {hbs[-1]:.6f}, read by the cycle {(stamp - t_hb) * 1e3:.1f} ms later, timeout "
          f"{timeout * 1e3:.0f} ms, first all-zero setpoint {(zeros[0] - deadline) * 1e3:.1f} ms after the timeout, "
          f"{cycles} SYNC cycles in between")
    (ok if cycles <= 2 else fail)(f"zero current commanded within {cycles} cycle(s) of the heartbeat timeout (bound 2)")
    # Every setpoint after that one stays zero (latched).
    later = [d for t, i, d in frames if 0x201 <= i <= 0x204 and t >= zeros[0] and len(d) == 8]
    (ok if all(all(c == 0 for c in setpoint_counts(d)) for d in later) else fail)(
        f"all {len(later)} setpoint frames after it are zero")
    f = latched_faults(work, name)
    (ok if f is not None and f & FAULT_BIT_HEARTBEAT else fail)(
        f"controller summary: faults latched {summary_value(os.path.join(work, name + '.ctrl.out'), 'faults latched')}")
    ctrl = read_csv(os.path.join(work, name + ".ctrl.csv"))
    (ok if ctrl and int(ctrl[-1]["faults"]) & FAULT_BIT_HEARTBEAT else fail)(
        f"controller CSV: last row faults = {ctrl[-1]['faults'] if ctrl else '?'}")
    done()


def counters(text, key):
    return sum(int(m) for m in re.findall(key + r" (\d+)", text))


def case_faults(work, name, sim_csv):
    bench_out = open(os.path.join(work, name + ".bench.out")).read()
    ctrl_out = os.path.join(work, name + ".ctrl.out")
    injected_rx = re.search(r"bench faults rx: frames (\d+) dropped \d+ repeated (\d+) corrupted (\d+)", bench_out)
    injected_tx = re.search(r"bench faults tx: frames (\d+) dropped \d+ repeated (\d+) corrupted (\d+)", bench_out)
    rx_rep, rx_cor = int(injected_rx.group(2)), int(injected_rx.group(3))
    tx_rep, tx_cor = int(injected_tx.group(2)), int(injected_tx.group(3))
    print(f"injected: to the nodes {rx_cor} corrupted, {rx_rep} repeated; from the nodes {tx_cor} corrupted, "
          f"{tx_rep} repeated")
    if min(rx_rep, rx_cor, tx_rep, tx_cor) == 0:
        fail("a fault kind was never injected (run too short?)")
    # Bench side: every node reads every protected frame on the bus (the one setpoint group holds both
    # coils, and the controller's heartbeat), so each injected corruption is one wrong CRC and each repeat
    # one REPEATED per node.
    node_lines = "\n".join(re.findall(r"^bench node .*$", bench_out, re.M))
    nodes = len(node_lines.splitlines())
    # A flipped bit can also make a current slot -2048, which the decoder refuses as a bad value: those
    # count as malformed.
    b_crc, b_rep = counters(node_lines, "wrong_crc"), counters(node_lines, "repeated")
    b_bad = counters(node_lines, "malformed")
    (ok if b_crc + b_bad == nodes * rx_cor else fail)(
        f"bench: {b_crc} wrong CRC + {b_bad} malformed = {nodes} nodes x {rx_cor} corrupted")
    (ok if b_rep == nodes * rx_rep else fail)(f"bench: {b_rep} repeated = {nodes} nodes x {rx_rep} repeated")
    # Controller side, against the capture: node frames (heartbeat, status, EMCY) failing their CRC and
    # identical back-to-back repeats, up to the controller's last NMT frame (its shutdown: it reads the bus
    # once more right after it). The bench runs on after the controller, so its injection totals are larger.
    frames = read_dump(os.path.join(work, name + ".dump"))
    end = max(t for t, i, _ in frames if i == 0x000)
    cap_crc = cap_rep = 0
    last = {}
    for t, i, d in frames:
        if t > end or not (0x081 <= i <= 0x0FF or 0x281 <= i <= 0x2FF or 0x701 <= i <= 0x77E):
            continue
        if not e2e_ok(i, d):
            cap_crc += 1
        elif last.get(i) == d:
            cap_rep += 1
        last[i] = d
    m = re.search(r"can e2e_rejected\s+(\d+) \(wrong crc (\d+), repeated (\d+)", open(ctrl_out).read())
    c_rej, c_crc, c_rep = int(m.group(1)), int(m.group(2)), int(m.group(3))
    print(f"controller: e2e_rejected {c_rej} (wrong crc {c_crc}, repeated {c_rep}); in the capture up to its "
          f"shutdown: {cap_crc} bad CRC, {cap_rep} repeats")
    # Lower bound: what the capture shows up to the shutdown, less one (a frame can arrive between the
    # controller's last read and its NMT frame); upper bound: what the bench injected in the whole run
    # (candump itself may miss frames on a stalled host, so the capture alone is not exact).
    (ok if cap_rep > 0 and cap_rep - 1 <= c_rep <= tx_rep else fail)(
        f"controller: {c_rep} repeated, within [{cap_rep - 1}, {tx_rep}]")
    (ok if cap_crc > 0 and cap_crc - 1 <= c_crc <= tx_cor else fail)(
        f"controller: {c_crc} wrong CRC, within [{cap_crc - 1}, {tx_cor}]")
    (ok if c_rej >= c_crc + c_rep else fail)(f"controller: e2e_rejected {c_rej} counts both")
    check_no_fault(work, name, "below the E2E fault threshold")
    check_tracking(work, name, sim_csv)
    done()


def first_all_zero_after(frames, t0):
    zeros = [t for t, i, d in frames if 0x201 <= i <= 0x204 and t > t0 and len(d) == 8
             and all(c == 0 for c in setpoint_counts(d))]
    return zeros[0] if zeros else None


def case_bench_faults(work, scenario_path):
    sc = scenario(scenario_path)
    period = 1.0 / sc["loop"]["rate_hz"]
    bits = {"overtemp": 1 << 4, "busoff": FAULT_BIT_HEARTBEAT, "stale": (1 << 5) | (1 << 3)}
    # Over-temperature: node 1's EMCY 0x4210, then zero current within 2 cycles of its arrival.
    frames = read_dump(os.path.join(work, "overtemp.dump"))
    emcy = [t for t, i, d in frames if i == 0x081 and len(d) == 8 and int.from_bytes(d[0:2], "little") == 0x4210]
    if not emcy:
        fail("over-temperature: no EMCY 0x4210 from node 1")
    else:
        z = first_all_zero_after(frames, emcy[0])
        cycles = sum(1 for t, i, _ in frames if i == 0x080 and z is not None and emcy[0] < t < z)
        (ok if z is not None and cycles <= 2 else fail)(
            f"over-temperature: EMCY 0x4210, zero current {cycles} cycle(s) later (bound 2)")
    # Bus-off burst: the bench falls silent; the heartbeat timeout latches a fault, zero current follows.
    frames = read_dump(os.path.join(work, "busoff.dump"))
    node_ids = [i for t, i, _ in frames if 0x701 <= i <= 0x77E]
    hb = sorted(t for t, i, _ in frames if i in set(node_ids))
    silent = max((b - a for a, b in zip(hb, hb[1:])), default=0.0)
    (ok if silent >= 0.5 else fail)(f"bus-off burst: longest silence of the nodes' heartbeats {silent * 1e3:.0f} ms")
    # Stale position: the position stops; the controller faults (position stale or estimator starved).
    for name in ("overtemp", "busoff", "stale"):
        f = latched_faults(work, name)
        (ok if f is not None and f & bits[name] else fail)(
            f"{name}: faults latched {summary_value(os.path.join(work, name + '.ctrl.out'), 'faults latched')}")
    # The stale-position fault must come from the stop, not before it: the stop is at bench time 2.0 s,
    # which is 2.0 - (controller epoch - bench epoch) on the loop's clock. Bound: the position timeout
    # plus two periods plus the largest gap between cycles before the fault (a stalled host).
    rows = read_csv(os.path.join(work, "stale.ctrl.csv"))
    ctrl_epoch = int(summary_value(os.path.join(work, "stale.ctrl.out"), "loop epoch").split()[0])
    bench_epoch = int(re.search(r"epoch (\d+) ns", open(os.path.join(work, "stale.bench.out")).read()).group(1))
    t_stop = 2.0 - (ctrl_epoch - bench_epoch) * 1e-9
    timeout = sc["supervisor"]["position_timeout_s"]
    first = next((k for k, r in enumerate(rows) if int(r["faults"]) & bits["stale"]), None)
    if first is None:
        fail("stale position: no stale-position or estimator fault in the log")
    else:
        t_fault = float(rows[first]["t_s"])
        ts = [float(r["t_s"]) for r in rows[max(0, first - 200):first + 1]]
        gap = max((b - a for a, b in zip(ts, ts[1:])), default=period)
        bound = timeout + 2 * period + gap
        (ok if t_stop <= t_fault <= t_stop + bound else fail)(
            f"stale position: stream stopped at loop time {t_stop:.3f} s, fault 0x{int(rows[first]['faults']):x} "
            f"{(t_fault - t_stop) * 1e3:.1f} ms later (bound {bound * 1e3:.1f} ms: timeout {timeout * 1e3:.0f} ms "
            f"+ 2 periods + largest cycle gap {gap * 1e3:.1f} ms)")
        if t_fault < t_stop:
            explain_fault(work, "stale")
    done()


class Run:
    """One run_pair run: capture, controller log and summary, bench truth and output, on one time axis."""

    def __init__(self, work, name):
        self.name = name
        self.frames = read_dump(os.path.join(work, name + ".dump"))
        self.rows = read_csv(os.path.join(work, name + ".ctrl.csv"))
        self.ctrl_out = os.path.join(work, name + ".ctrl.out")
        self.bench_out = open(os.path.join(work, name + ".bench.out")).read()
        self.truth = read_csv(os.path.join(work, name + ".truth.csv"))
        epoch = summary_value(self.ctrl_out, "loop epoch")
        m = re.match(r"(\d+) ns CLOCK_MONOTONIC, (\d+) ns CLOCK_REALTIME", epoch)
        self.mono_epoch_ns, self.rt_epoch_ns = int(m.group(1)), int(m.group(2))
        self.bench_epoch_ns = int(re.search(r"epoch (\d+) ns", self.bench_out).group(1))
        # The bench's ticks (one truth row each) on loop time.
        self.bench_ticks = [int(r["t_mono_ns"]) * 1e-9 - self.mono_epoch_ns * 1e-9 for r in self.truth]

    def bench_to_loop(self, t_bench):
        return t_bench - (self.mono_epoch_ns - self.bench_epoch_ns) * 1e-9

    def loop_to_capture(self, t_loop):
        return self.rt_epoch_ns * 1e-9 + t_loop

    def capture_to_loop(self, t_rt):
        return t_rt - self.rt_epoch_ns * 1e-9

    def first_row(self, bit):
        return next((k for k, r in enumerate(self.rows) if int(r["faults"]) & bit), None)

    def largest_gap(self, t0, t1):
        """Largest gap (loop time) between the controller's consecutive cycles, and between the bench's
        consecutive ticks, that ends in [t0, t1]: how long this host left either process unscheduled."""
        ts = [float(r["t_s"]) for r in self.rows]
        loop = max((b - a for a, b in zip(ts, ts[1:]) if t0 <= b <= t1), default=0.0)
        tb = self.bench_ticks
        bench = max((b - a - BENCH_TICK_S for a, b in zip(tb, tb[1:]) if t0 <= b <= t1), default=0.0)
        return loop, max(bench, 0.0)

    def setpoints(self):
        return [(t, d) for t, i, d in self.frames if 0x201 <= i <= 0x204 and len(d) == 8]

    def bench_freeze_before(self, t, span=0.6):
        """The longest the bench went without a tick (its truth log, one row per tick) in the span before
        loop time t, less the tick itself."""
        tb = self.bench_ticks
        return max((b - a - BENCH_TICK_S for a, b in zip(tb, tb[1:]) if t - span <= b and a <= t), default=0.0)

    def stall_explains(self, bits, t, sc):
        """Why a fault that no injection caused latched at loop time t, when this host's stall explains it: a
        bench frozen for longer than the margin of the timeout it tripped (a whole-guest freeze, after which
        the controller may run before the bench and find nothing new). None when it does not."""
        can, sup = sc["can"], sc.get("supervisor", {})
        freeze = self.bench_freeze_before(t)
        margins = []
        if bits & FAULT_BIT_HEARTBEAT:
            # A heartbeat is at most one period old when the freeze begins.
            margins.append(can["heartbeat_period_s"] * (can.get("heartbeat_timeout_factor", 3.0) - 1.0))
        if bits & (FAULT_BIT_POSITION_STALE | FAULT_BIT_ESTIMATOR):
            sensor_period = 1.0 / sc["sim"]["sensor"]["rate_hz"]
            timeout = min(sup.get("position_timeout_s", 0.05), sc.get("estimator", {}).get("starvation_s", 0.05))
            margins.append(timeout - sensor_period)
        if margins and not bits & ~(FAULT_BIT_HEARTBEAT | FAULT_BIT_POSITION_STALE | FAULT_BIT_ESTIMATOR) and \
                freeze >= min(margins):
            return (f"fault 0x{bits:x} at loop time {t:.3f} s after the bench went {freeze * 1e3:.0f} ms without a "
                    f"tick (the timeout's margin: {min(margins) * 1e3:.0f} ms)")
        return None


def check_injected_fault(run, bit, t_inject, latency, latency_why, same_cycle=0, after_deadline=(0, math.inf)):
    """The checks every fault injected through the bench shares. t_inject is on loop time; latency is the
    derived worst case from the injection to the cycle that must latch the fault on an unloaded host
    (latency_why says how); the bound adds the largest stall of either process over that interval.
    Returns the loop time of detection, or None.

    - precondition: tracking with current commanded before the injection, no fault yet (else the test
      proves nothing);
    - the fault bit latched, in the CSV and by name in the summary, in a cycle that ended after the
      injection and began within the bound; the first faulted row holds no other bit (another source
      coming first is a regression) but those in same_cycle (set by the same input), and those of
      after_deadline = (bits, loop time) when the row comes after that source's own deadline (a stall let
      both pass);
    - the reaction: the controller's SYNC frames in the capture between the detection cycle's start and
      the first all-zero setpoint frame, at most 2 (the supervisor commands zero in the detection cycle
      itself; its setpoint frames precede its SYNC, so 0 is expected); every setpoint frame after it zero.
    """
    label = run.name if run.name == FAULT_NAMES[bit] else f"{run.name}: {FAULT_NAMES[bit]}"
    # The cycles that ended before the injection (the next began at or before it): a cycle that began
    # before it and was stalled past it may read the fault, and is judged below as the detection.
    before = [r for r, nxt in zip(run.rows, run.rows[1:]) if float(nxt["t_s"]) <= t_inject]
    if not before or before[-1]["state"] != TRACKING:
        fail(f"{label}: not tracking when injected at loop time {t_inject:.3f} s "
             f"(state {before[-1]['state'] if before else '?'})")
    early = [r for r in before if r["faults"] != "0"]
    if early:
        unexpected_fault(run, int(early[0]["faults"]), float(early[0]["t_s"]),
                         f"{label}: fault 0x{int(early[0]['faults']):x} at {early[0]['t_s']} s, before the injection")
    t_inj_rt = run.loop_to_capture(t_inject)
    live = [d for t, d in run.setpoints()
            if t_inj_rt - 0.5 <= t < t_inj_rt and any(c != 0 for c in setpoint_counts(d))]
    (ok if live else fail)(f"{label}: {len(live)} setpoint frames with current in the 0.5 s before the injection")
    k = run.first_row(bit)
    summary = summary_value(run.ctrl_out, "faults latched") or "0x0 (no summary)"
    latched = int(summary.split()[0], 16)
    (ok if latched & bit and FAULT_NAMES[bit] in summary else fail)(f"{label}: summary 'faults latched {summary}'")
    if k is None:
        fail(f"{label}: the bit 0x{bit:x} never appears in the CSV")
        explain_fault(os.path.dirname(run.ctrl_out), run.name)
        return None
    t_det = float(run.rows[k]["t_s"])
    # The cycle's start is its row's time; it reads its inputs later, so the cycle that sees the injected
    # fault may begin just before the injection, but it ends (the next row) after it.
    t_end = float(run.rows[k + 1]["t_s"]) if k + 1 < len(run.rows) else math.inf
    loop_gap, bench_gap = run.largest_gap(t_inject - 0.05, t_det)
    bound = latency + loop_gap + bench_gap
    (ok if t_end > t_inject and t_det <= t_inject + bound else fail)(
        f"{label}: injected at loop time {t_inject:.3f} s, latched {(t_det - t_inject) * 1e3:.1f} ms later (bound "
        f"{bound * 1e3:.1f} ms: {latency_why} {latency * 1e3:.0f} ms + largest stall, loop {loop_gap * 1e3:.1f} "
        f"ms + bench {bench_gap * 1e3:.1f} ms)")
    first = next(r for r in run.rows if r["faults"] != "0")
    first_bits = int(first["faults"])
    others = first_bits & ~bit & ~same_cycle
    late_bits, deadline = after_deadline
    if first is not run.rows[k]:
        unexpected_fault(run, first_bits, float(first["t_s"]), f"{label}: 0x{first_bits:x} latched first, at {first['t_s']} s")
    elif others & ~late_bits:
        fail(f"{label}: latched together with 0x{others:x}")
    elif others and t_det < deadline:
        fail(f"{label}: latched together with 0x{others:x}, before that source's own deadline "
             f"({(deadline - t_inject) * 1e3:.1f} ms after the injection)")
    else:
        ok(f"{label}: first fault row 0x{first_bits:x} (all latched by the end: 0x{latched:x})")
    # Reaction, on the capture's clock.
    t_det_rt = run.loop_to_capture(t_det)
    z = first_all_zero_after(run.frames, t_det_rt)
    if z is None:
        fail(f"{label}: no all-zero setpoint frame after the detection")
        return t_det
    cycles = sum(1 for t, i, _ in run.frames if i == SYNC_ID and t_det_rt < t < z)
    (ok if cycles <= 2 else fail)(
        f"{label}: first all-zero setpoints {(z - t_det_rt) * 1e3:.1f} ms after the detection cycle began, "
        f"{cycles} SYNC cycle(s) in between (bound 2)")
    later = [d for t, d in run.setpoints() if t >= z]
    live = [d for d in later if any(c != 0 for c in setpoint_counts(d))]
    (ok if later and not live else fail)(f"{label}: {len(later)} setpoint frames after it, {len(live)} with current")
    return t_det


def check_only_fault(work, name, bit):
    """Nothing else latched by the end of the run: in particular the drivers that the safe state stopped
    (NMT stop, heartbeats then say 0x04) are not read as a driver leaving operational."""
    f = latched_faults(work, name)
    msg = f"{name}: latched by the end 0x{f if f is not None else -1:x}, the injected fault's 0x{bit:x} alone"
    if f == bit:
        ok(msg)
        return
    run = Run(work, name)
    extra = next((r for r in run.rows if int(r["faults"]) & ~bit), None)
    if f is None or extra is None:
        fail(msg)
    else:
        unexpected_fault(run, int(extra["faults"]) & ~bit, float(extra["t_s"]), msg)


def case_supervisor_faults(work, scenario_path, t_bench, shift_m, burst_s, node):
    """Faults injected through the bench at bench time t_bench: the position shifted out of the workspace
    (run 'outside'), NaN positions (run 'nan'), driver node `node` dropping to pre-operational unasked (run
    'preop'), every node frame's CRC corrupted for burst_s (run 'e2e')."""
    sc = scenario(scenario_path)
    t_bench, shift_m, burst_s, node = float(t_bench), float(shift_m), float(burst_s), int(node)
    period = 1.0 / sc["loop"]["rate_hz"]
    sensor_period = 1.0 / sc["sim"]["sensor"]["rate_hz"]
    # Position faults: the first altered datagram leaves the bench at its first tracker output at or after
    # the injection (outputs every sensor period, checked on the bench's tick); the loop reads the socket
    # once a cycle and latches in the cycle that reads it. 10 + 1 + 5 ms in this scenario.
    latency = sensor_period + BENCH_TICK_S + period
    why = "sensor period + bench tick + loop period"

    run = Run(work, "outside")
    # The shift must carry every position inside the box out of it: wider than the box. The box is the
    # controller's own (its summary), and that the robot was inside it before the injection is checked
    # by the absence of an earlier fault.
    workspace = summary_value(run.ctrl_out, "supervisor").split("workspace")[1]
    box = re.findall(r"\[([-\d.eE+]+), ([-\d.eE+]+)\]", workspace)
    lo, hi = float(box[0][0]), float(box[0][1])
    (ok if abs(shift_m) > hi - lo else fail)(
        f"outside: shift {shift_m} m on axis 0 against the workspace box [{lo}, {hi}] m (width {hi - lo:.3g} m)")
    m = re.search(r"bench tracker faults: offset (\d+) nan (\d+)", run.bench_out)
    (ok if m and int(m.group(1)) > 0 else fail)(
        f"outside: the bench sent {m.group(1) if m else '?'} shifted datagrams")
    check_injected_fault(run, FAULT_BIT_POSITION_OUTSIDE, run.bench_to_loop(t_bench), latency, why)
    check_only_fault(work, "outside", FAULT_BIT_POSITION_OUTSIDE)

    run = Run(work, "nan")
    m = re.search(r"bench tracker faults: offset (\d+) nan (\d+)", run.bench_out)
    (ok if m and int(m.group(2)) > 0 else fail)(f"nan: the bench sent {m.group(2) if m else '?'} NaN datagrams")
    pos = summary_value(run.ctrl_out, "position") or ""
    nf = re.search(r"(\d+) non-finite", pos)
    (ok if nf and int(nf.group(1)) > 0 else fail)(f"nan: controller's position source: {pos}")
    # The non-finite bit alone: a NaN coordinate is not also "outside the workspace".
    check_injected_fault(run, FAULT_BIT_POSITION_NON_FINITE, run.bench_to_loop(t_bench), latency, why)
    check_only_fault(work, "nan", FAULT_BIT_POSITION_NON_FINITE)

    # A node leaves operational without an EMCY: its next heartbeat (at most one heartbeat period after the
    # drop, which happens on the bench tick at or after the injection) says pre-operational, and the loop
    # latches in the cycle that reads it. 100 + 1 + 5 ms in this scenario. The bit alone: the node is alive.
    run = Run(work, "preop")
    t_inject = run.bench_to_loop(t_bench)
    t_inj_rt = run.loop_to_capture(t_inject)
    hb = [(t, d[0]) for t, i, d in run.frames if i == 0x700 + node and len(d) >= 1 and e2e_ok(i, d)]
    preop = [t for t, state in hb if state == NMT_PRE_OPERATIONAL and t >= t_inj_rt]
    (ok if preop else fail)(f"preop: node {node} heartbeats pre-operational (0x7F) in the capture after the "
                            f"injection: {len(preop)}")
    emcy = [t for t, i, d in run.frames if i == 0x080 + node and t >= t_inj_rt]
    detected = check_injected_fault(run, FAULT_BIT_NOT_OPERATIONAL, t_inject,
                                    sc["can"]["heartbeat_period_s"] + BENCH_TICK_S + period,
                                    "heartbeat period + bench tick + loop period")
    if preop and detected is not None:
        # Against the capture: the cycle after the first pre-operational heartbeat reached the bus latches.
        late = detected - run.capture_to_loop(preop[0])
        loop_gap, _ = run.largest_gap(t_inject - 0.05, detected + 1.0)
        (ok if late <= max(period, loop_gap) else fail)(
            f"preop: latched {late * 1e3:.1f} ms after the first pre-operational heartbeat reached the bus "
            f"(bound one period or the largest cycle gap, {max(period, loop_gap) * 1e3:.1f} ms)")
        early_emcy = [t for t in emcy if run.capture_to_loop(t) <= detected]
        (ok if not early_emcy else fail)(f"preop: no EMCY from node {node} up to the detection ({len(early_emcy)})")
    check_only_fault(work, "preop", FAULT_BIT_NOT_OPERATIONAL)

    # E2E: from the injection every node frame fails its CRC. The status frames alone (one per coil channel
    # every status period; the heartbeats come on top and are left out, a lower bound on the rate) fill
    # the controller's leaky bucket, which leaks e2e_fault_count per e2e_window_s and faults above
    # e2e_fault_count: the n-th failure comes at most ceil(n / channels) status periods after the
    # injection, n the first count with n - leak x that time > e2e_fault_count. In this scenario 12 frames,
    # 6 x 20 ms = 120 ms; then one loop period to read them and a bench tick.
    run = Run(work, "e2e")
    can, sup = sc["can"], sc.get("supervisor", {})
    count = sup.get("e2e_fault_count", E2E_FAULT_COUNT_DEFAULT)
    leak = count / sup.get("e2e_window_s", E2E_WINDOW_S_DEFAULT)
    channels = len(sc["coils"]["current_limit_a"])
    status_period = can["status_period_s"]
    n = 1
    while n - leak * math.ceil(n / channels) * status_period <= count:
        n += 1
    fill = math.ceil(n / channels) * status_period
    timeout = can["heartbeat_period_s"] * can.get("heartbeat_timeout_factor", 3.0)
    t_inject = run.bench_to_loop(t_bench)
    t_inj_rt = run.loop_to_capture(t_inject)
    node_ids = set(can["node_ids"])
    last_hb = [max((t for t, i, d in run.frames if i == 0x700 + nid and t < t_inj_rt and e2e_ok(i, d)),
                   default=None) for nid in node_ids]
    if None in last_hb:
        fail("e2e: a node sent no good heartbeat before the injection")
        done()
    hb_deadline = run.capture_to_loop(min(last_hb)) + timeout
    # The race the test is about: without the bucket, the heartbeat timeout would latch first, at the
    # earliest node's last good heartbeat + timeout (at least timeout - heartbeat period after the
    # injection: 200 ms here, against the bucket's 126 ms).
    # By the scenario's numbers the race is the bucket's (at least timeout - heartbeat period after the
    # injection for the heartbeat); in the run, a stall that held the last heartbeat back shortens it.
    (ok if fill + period + BENCH_TICK_S < timeout - can["heartbeat_period_s"] else fail)(
        f"e2e: {n} failures fill the bucket ({count} per {count / leak:g} s) within {fill * 1e3:.0f} ms, ahead of "
        f"the heartbeat timeout's {(timeout - can['heartbeat_period_s']) * 1e3:.0f} ms at the least")
    if not t_inject + fill + period + BENCH_TICK_S < hb_deadline:
        inconclusive(f"e2e: the last good heartbeat came {(t_inject - (hb_deadline - timeout)) * 1e3:.0f} ms before "
                     f"the injection (a stall held it back): the heartbeat timeout could come first")
    # The failures as the capture saw them (EMCY 0x080 + node, status 0x280 + node, heartbeat 0x700 + node).
    from_nodes = [(t, i, d) for t, i, d in run.frames if any(i - base in node_ids for base in (0x080, 0x280, 0x700))]
    bad = [t for t, i, d in from_nodes if not e2e_ok(i, d)]
    early = [t for t in bad if t < t_inj_rt]
    (ok if not early else fail)(f"e2e: {len(early)} node frames with a bad CRC before the injection")
    m = re.search(r"bench tx corrupt burst: (\d+) frames", run.bench_out)
    (ok if m and int(m.group(1)) >= n and len(bad) >= n else fail)(
        f"e2e: the bench corrupted {m.group(1) if m else '?'} frames, {len(bad)} in the capture (>= {n})")
    t_det = check_injected_fault(run, FAULT_BIT_E2E, t_inject, fill + BENCH_TICK_S + period,
                                 f"{n} failures at {channels} per {status_period * 1e3:.0f} ms + tick + loop period",
                                 after_deadline=(FAULT_BIT_HEARTBEAT, hb_deadline))
    if len(bad) >= n:
        # Against the capture: the cycle after the n-th failure reached the bus latches (one period, or the
        # largest gap between cycles when the loop was late).
        t_nth = run.capture_to_loop(bad[n - 1])
        loop_gap, _ = run.largest_gap(t_inject - 0.05, t_nth + 1.0)
        if t_det is not None:
            late = t_det - t_nth
            (ok if late <= max(period, loop_gap) else fail)(
                f"e2e: latched {late * 1e3:.1f} ms after the {n}th failure reached the bus (bound one period or "
                f"the largest cycle gap, {max(period, loop_gap) * 1e3:.1f} ms)")
        if t_nth >= hb_deadline:
            inconclusive(f"e2e: the {n}th failure reached the bus {(t_nth - hb_deadline) * 1e3:.1f} ms after the "
                         f"heartbeat deadline: the bench stalled, and the race was not run")
    k = run.first_row(FAULT_BIT_HEARTBEAT)
    if t_det is not None and k is not None:
        print(f"  e2e: the heartbeat fault latched too, {(float(run.rows[k]['t_s']) - t_det) * 1e3:.1f} ms after the "
              f"E2E fault (the burst, {burst_s:g} s, outlasts the heartbeat timeout, {timeout:g} s)")
    done()


def case_bad_input(work):
    out = open(os.path.join(work, "missing.out")).read()
    rc = open(os.path.join(work, "missing.rc")).read().split()[1]
    (ok if rc != "0" else fail)(f"missing interface: exit status {rc}")
    named = [l for l in out.splitlines() if "vcan9" in l]
    (ok if named else fail)(f"missing interface: message names it: {named[0] if named else out.strip()}")
    rc = open(os.path.join(work, "down.ctrl.rc")).read().split()[1]
    (ok if rc == "0" else fail)(f"interface down mid-run: controller exit status {rc} (no crash)")
    ctrl_out = open(os.path.join(work, "down.ctrl.out")).read()
    f = latched_faults(work, "down")
    (ok if f is not None and f & FAULT_BIT_BUS else fail)(
        f"interface down: faults latched {summary_value(os.path.join(work, 'down.ctrl.out'), 'faults latched')}")
    (ok if "interface_down 1" in ctrl_out else fail)("interface down reported in the link summary")
    ctrl = read_csv(os.path.join(work, "down.ctrl.csv"))
    faulted = [r for r in ctrl if int(r["faults"]) & FAULT_BIT_BUS]
    nonzero = [r for r in faulted if any(float(r[k]) != 0.0 for k in r if re.fullmatch(r"i\d+_a", k))]
    (ok if faulted and not nonzero else fail)(
        f"after the bus fault {len(faulted)} cycles, {len(nonzero)} with a non-zero current command")
    done()


def main():
    case, args = sys.argv[1], sys.argv[2:]
    if case == "tracking":
        case_tracking(*args)
    elif case == "dbc":
        case_dbc(*args)
    elif case == "kill":
        case_kill(*args)
    elif case == "heartbeat":
        case_heartbeat(args[0], args[1], args[2], int(args[3]))
    elif case == "faults":
        case_faults(*args)
    elif case == "bench_faults":
        case_bench_faults(*args)
    elif case == "supervisor_faults":
        case_supervisor_faults(*args)
    elif case == "bad_input":
        case_bad_input(*args)
    else:
        sys.exit(f"unknown case {case}")


if __name__ == "__main__":
    main()
