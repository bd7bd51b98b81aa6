"""hil.chaos: closed loop under a seeded schedule of faults (tests/hil/chaos_schedule.py), each followed by
the operator's reset, judged from the capture and the logs (hil_chaos_check.py).

Every cycle of the capture: the setpoints the controller sent (decoded here from the protocol's layout,
docs/can-protocol.md, E2E checked against drivers/tests/e2e_reference.py) within each coil's current limit
and, mapped to the gradient through [coils] actuation_tpm_per_a, within the cap; zero in the cycle that
detects a fault or the next, and zero until the operator armed again; no non-finite value in the log; the
log and the timing log whole; the controller's resident memory flat. Every injected fault: detected within
its bound (derived below from the scenario's numbers plus the largest stall of either process), its kind
among the bits latched; the drivers' watchdog zeroing the coils while the controller is stopped.

Cycles are named by the capture's order, not its time stamps: every cycle sends its setpoints and then its
SYNC, one SYNC a logged row (hilcheck/states.py heartbeats_by_cycle). A capture that lost a SYNC, or whose
SYNC counter skips, cannot say which cycle sent what: the run is not judged.
"""
import bisect
import math
import re

from . import fault_bits
from .e2e import e2e_ok
from .operator_run import TRACKING, WAITING
from .report import done, fail, inconclusive, ok
from .run import BENCH_STALL_S, BENCH_TICK_S, frames_by_cycle, s12, setpoint_counts, whole_lines

SETPOINT_IDS = range(0x201, 0x205)
CYCLE_IDS = set(SETPOINT_IDS) | {0x200}  # the classic setpoint frames and the FD one
COILS_PER_FRAME = 4
INVALID_COUNT = -2048            # docs/can-protocol.md: -2048 is not a current
# [supervisor] defaults (firmware/config/supervisor_config.hpp) where the scenario leaves them out.
E2E_FAULT_COUNT_DEFAULT = 10
E2E_WINDOW_S_DEFAULT = 1.0
MEMORY_GROWTH = 0.01             # resident memory at the end within 1 % of the reference sample
MEMORY_REFERENCE_S = 60.0        # the reference: after the first minute (a third of a shorter run)


# ---- the per-cycle invariants: pure functions of the capture, the log and the scenario -----------------

def cycles_of(cap, n_rows):
    """[(sync counter, [(id, data)] setpoint frames)] one per cycle, in the capture's order, or (None,
    why) when the capture cannot name each frame's cycle (run.frames_by_cycle)."""
    cycles, why = frames_by_cycle(cap, n_rows, CYCLE_IDS)
    if cycles is None:
        return None, why
    return [(counter, [(i, d) for _, i, d in frames]) for counter, frames in cycles], None


def coil_currents(frames, coils, scale):
    """The commanded current of every coil [A] from a cycle's classic setpoint frames (None where no frame
    held it), and what is wrong with the frames."""
    currents, wrong = [None] * coils, []
    for i, d in frames:
        if i == 0x200 or len(d) != 8:
            wrong.append(f"0x{i:03x}: {len(d)} bytes, expected a classic 8-byte setpoint frame")
            continue
        v = int.from_bytes(d[:6], "little")
        for slot in range(COILS_PER_FRAME):
            c = s12((v >> (12 * slot)) & 0xFFF)
            coil = COILS_PER_FRAME * (i - 0x201) + slot
            if c == INVALID_COUNT:
                wrong.append(f"0x{i:03x} slot {slot}: the invalid count -2048")
            elif coil < coils:
                currents[coil] = c * scale
            elif c != 0:
                wrong.append(f"0x{i:03x} slot {slot}: {c} counts in a slot no coil uses")
    return currents, wrong


def limit_violations(cycles, sc):
    """[(cycle, message)] for every cycle whose setpoints break the protocol or a limit: a bad E2E trailer
    or a counter other than its SYNC's; a coil over its current_limit_a; a gradient A i over the cap by more
    than the counts' rounding (half a count on every coil: sum_j |A_rj| scale / 2 on axis r)."""
    coils_sc = sc["coils"]
    limits = coils_sc["current_limit_a"]
    a = coils_sc["actuation_tpm_per_a"]
    scale = sc["can"].get("current_scale_a_per_count", 0.01)
    cap = sc["limits"]["gradient_cap_tpm"]
    rounding = math.sqrt(sum((sum(abs(x) for x in row) * scale / 2) ** 2 for row in a))
    out = []
    for k, (counter, frames) in enumerate(cycles):
        for i, d in frames:
            if not e2e_ok(i, d):
                out.append((k, f"0x{i:03x} {d.hex()}: E2E CRC wrong"))
            elif len(d) == 8 and d[6] & 0x0F != counter:
                out.append((k, f"0x{i:03x}: E2E counter {d[6] & 0x0F}, its SYNC's {counter}"))
        currents, wrong = coil_currents(frames, len(limits), scale)
        out += [(k, w) for w in wrong]
        for j, (x, lim) in enumerate(zip(currents, limits)):
            if x is not None and abs(x) > lim + 1e-9:
                out.append((k, f"coil {j}: {x:.2f} A over its limit {lim} A"))
        if None not in currents:
            g = math.sqrt(sum(sum(ar * x for ar, x in zip(row, currents)) ** 2 for row in a))
            if g > cap + rounding:
                out.append((k, f"gradient {g:.5f} T/m over the cap {cap} T/m (+ {rounding:.2g} T/m of rounding)"))
    return out


def unlogged_columns(rows):
    """The columns empty in every row: what this HAL does not know (the truth y, v, vf, which only the
    simulated HAL has, firmware/csv_log.cpp)."""
    return [c for c in (rows[0] if rows else {}) if all(r[c] == "" for r in rows)]


def non_finite(rows):
    """[(row, column, text)] of every log field that is not a finite number, the unlogged columns left out."""
    skip = set(unlogged_columns(rows))
    out = []
    for k, r in enumerate(rows):
        for col, v in r.items():
            if col in skip:
                continue
            try:
                x = float(v)
            except (TypeError, ValueError):
                out.append((k, col, v))
                continue
            if not math.isfinite(x):
                out.append((k, col, v))
    return out


def detections(rows):
    """The rows where a fault latched: faults nonzero after a row without (or the first row)."""
    f = [int(r["faults"]) for r in rows]
    return [k for k in range(len(f)) if f[k] and (k == 0 or not f[k - 1])]


def rearm_after(rows, k):
    """The first row after k in which the operator has armed again (tracking), or len(rows)."""
    return next((j for j in range(k + 1, len(rows)) if int(rows[j]["state"]) == int(TRACKING)), len(rows))


def zero_cycle(frames):
    return bool(frames) and all(all(c == 0 for c in setpoint_counts(d)) for _, d in frames)


def reaction_violations(cycles, rows):
    """[(detecting row, message)]: the setpoints of the detecting cycle or the next must be zero, and every
    cycle's from then until the operator armed again; the log's commanded currents zero from the
    detecting row on."""
    out = []
    coils = [c for c in rows[0] if re.fullmatch(r"i\d+_a", c)] if rows else []
    for k in detections(rows):
        end = rearm_after(rows, k)
        z = next((j for j in range(k, min(k + 2, len(cycles))) if zero_cycle(cycles[j][1])), None)
        if z is None:
            out.append((k, f"fault 0x{int(rows[k]['faults']):x} at row {k}: setpoints not zero in that cycle or "
                           f"the next"))
            continue
        live = [j for j in range(z, min(end, len(cycles))) if not zero_cycle(cycles[j][1])]
        if live:
            out.append((k, f"fault at row {k}: current in {len(live)} cycle(s) before the re-arm at row {end}, "
                           f"first row {live[0]}"))
        logged = [j for j in range(k, end) if any(float(rows[j][c]) != 0.0 for c in coils)]
        if logged:
            out.append((k, f"fault at row {k}: the log commands current in {len(logged)} row(s) before the "
                           f"re-arm, first row {logged[0]}"))
    return out


def judge_cycles(cap, rows, sc):
    """The per-cycle invariants over a whole run, reported (ok, FAIL, INCONCLUSIVE); the cycles, or None."""
    cycles, why = cycles_of(cap, len(rows))
    if cycles is None:
        inconclusive(f"cycles not judged: {why}: the capture cannot name each frame's cycle")
        return None
    bad = limit_violations(cycles, sc)
    (ok if not bad else fail)(
        f"{len(cycles)} cycles: every setpoint frame well formed and within the coil limits and the gradient cap"
        + (f"; {len(bad)} not, first cycle {bad[0][0]}: {bad[0][1]}" if bad else ""))
    nf = non_finite(rows)
    (ok if not nf else fail)(f"no non-finite value in {len(rows)} log rows (not logged on this HAL: "
                             f"{', '.join(unlogged_columns(rows)) or 'none'})" +
                             (f"; {len(nf)}, first row {nf[0][0]} {nf[0][1]} = {nf[0][2]!r}" if nf else ""))
    late = reaction_violations(cycles, rows)
    n = len(detections(rows))
    (ok if not late else fail)(
        f"{n} detections: zero setpoints in the detecting cycle or the next, zero until the re-arm"
        + (f"; {len(late)} not: {late[0][1]}" if late else ""))
    return cycles


# ---- the injected faults -------------------------------------------------------------------------------

def e2e_fill_s(sc):
    """[s] until the status frames' CRC failures overfill the controller's leaky bucket (the reasoning of
    hilcheck/supervisor_faults.py): ceil(n / channels) status periods for the first n that exceed
    e2e_fault_count with the bucket's leak over that time."""
    can, sup = sc["can"], sc.get("supervisor", {})
    count = sup.get("e2e_fault_count", E2E_FAULT_COUNT_DEFAULT)
    leak = count / sup.get("e2e_window_s", E2E_WINDOW_S_DEFAULT)
    channels = len(sc["coils"]["current_limit_a"])
    n = 1
    while n - leak * math.ceil(n / channels) * can["status_period_s"] <= count:
        n += 1
    return math.ceil(n / channels) * can["status_period_s"]


def kinds(sc):
    """{kind: (bits it may latch, latency bound [s] from the injection on an unloaded host, why, the
    shortest span that must be detected [s])}: the bounds of hil.supervisor_faults, hil.bench_faults,
    hil.heartbeat and hil.kill for the same faults."""
    can, sup, est = sc["can"], sc.get("supervisor", {}), sc.get("estimator", {})
    period = 1.0 / sc["loop"]["rate_hz"]
    sensor = 1.0 / sc["sim"]["sensor"]["rate_hz"]
    hb = can["heartbeat_period_s"]
    hb_timeout = hb * can.get("heartbeat_timeout_factor", 3.0)
    stale = min(sup.get("position_timeout_s", 0.05), est.get("starvation_s", 0.05))
    watchdog = can["watchdog_cycles"] * period
    fill = e2e_fill_s(sc)
    b = fault_bits
    tick = BENCH_TICK_S
    # The shortest span that must be detected: one the bench's ticks (and its tracker's frames) fall in.
    return {
        "position-nan": (b.POSITION_NON_FINITE, sensor + tick + period, "sensor period + tick + loop period", sensor),
        "position-offset": (b.POSITION_OUTSIDE, sensor + tick + period, "sensor period + tick + loop period", sensor),
        "position-stop": (b.POSITION_STALE | b.ESTIMATOR, stale + sensor + tick + period,
                          "staleness limit + sensor period + tick + loop period", stale + sensor),
        "stop-bench": (b.POSITION_STALE | b.ESTIMATOR | b.HEARTBEAT, stale + sensor + tick + period,
                       "staleness limit + sensor period + tick + loop period", stale + sensor),
        "tx-corrupt": (b.E2E | b.HEARTBEAT, fill + tick + period,
                       "the E2E bucket's fill + tick + loop period", fill + tick),
        "rx-corrupt": (b.DRIVER_EMERGENCY | b.NOT_OPERATIONAL, watchdog + 2 * tick + period,
                       "the drivers' watchdog + 2 ticks + loop period", watchdog + tick),
        "heartbeat-stop": (b.HEARTBEAT, hb_timeout + hb + tick + period,
                           "heartbeat timeout + a heartbeat period + tick + loop period", hb_timeout),
        "over-temperature": (b.DRIVER_EMERGENCY, tick + period, "tick + loop period", tick),
        "pre-operational": (b.NOT_OPERATIONAL, hb + tick + period, "heartbeat period + tick + loop period", tick),
        # From SIGCONT: the first cycles after the stop read the drivers' EMCY 0xFF02 (the stop outlasts
        # their watchdog) or their heartbeat's stopped state.
        "stop-controller": (b.DRIVER_EMERGENCY | b.NOT_OPERATIONAL, 2 * period + tick,
                            "from SIGCONT: 2 loop periods + tick", watchdog + tick),
    }


class Gaps:
    """The gaps between the controller's consecutive cycles and between the bench's consecutive ticks, for
    windowed queries over a long run (bisect, then a slice: the 10-minute run has 10^5 rows and 10^6 ticks)."""

    def __init__(self, r):
        self.loop_end = r.t[1:]
        self.loop = [b - a for a, b in zip(r.t, r.t[1:])]
        tb = r.bench_ticks
        self.bench_end = tb[1:]
        self.bench = [b - a - BENCH_TICK_S for a, b in zip(tb, tb[1:])]
        self.stalls = [(a, b) for a, b in zip(tb, tb[1:]) if b - a - BENCH_TICK_S > BENCH_STALL_S]

    def largest(self, t0, t1):
        """As Run.largest_gap: the largest loop gap and bench gap (less a tick) ending in [t0, t1]."""
        def worst(ends, gaps):
            lo, hi = bisect.bisect_left(ends, t0), bisect.bisect_right(ends, t1)
            return max(gaps[lo:hi], default=0.0)
        return worst(self.loop_end, self.loop), max(worst(self.bench_end, self.bench), 0.0)

    def forgiven(self, t0, t1):
        """[s] of [t0, t1] the bench spent stalled: its tick gaps longer than kStallNs (which it forgives its
        watchdogs), each counted for its overlap with the span."""
        return sum(max(0.0, min(b, t1) - max(a, t0)) for a, b in self.stalls)


def injections(r, plan):
    """Each planned fault with its start and end on loop time: the bench's epoch for what the bench
    injects, the player's log for the signals."""
    stops = {"stop-controller": [], "stop-bench": []}
    pending = {}
    for t, what in r.steps:
        kind, _, path = what.partition(":")
        if kind in ("sigstop", "sigcont"):
            who = "stop-controller" if path.endswith(".ctrl.pid") else "stop-bench"
            if kind == "sigstop":
                pending[who] = t
            else:
                stops[who].append((pending.pop(who), t))
    out = []
    for f in plan["faults"]:
        if f["kind"] in stops:
            if not stops[f["kind"]]:
                fail(f"{f['kind']} at player time {f['at_player_s']} s: not in the player's log")
                continue
            t0, t1 = stops[f["kind"]].pop(0)
        else:
            t0 = r.bench_to_loop(f["at_bench_s"])
            t1 = r.bench_to_loop(f["at_bench_s"] + f["for_s"])
        out.append(dict(f, t0=t0, t1=t1))
    return out


def row_at(r, t):
    """The last row that began at or before loop time t (the cycle running then), or None."""
    k = bisect.bisect_right(r.t, t) - 1
    return k if k >= 0 else None


def judge_fault(r, f, table, stats, gaps):
    bits, latency, why, shortest = table[f["kind"]]
    label = f"{f['kind']}{' node ' + str(f['node']) if 'node' in f else ''} at {f['t0']:.3f} s for {f['for_s']} s"
    s = stats.setdefault(f["kind"], {"n": 0, "detected": [], "masked": 0, "short": 0, "bound": 0.0})
    s["n"] += 1
    k0 = row_at(r, f["t0"])
    if k0 is None or r.state[k0] != int(TRACKING) or r.faults[k0]:
        s["masked"] += 1
        print(f"  {label}: masked (state {r.state[k0] if k0 is not None else '?'}, faults "
              f"0x{r.faults[k0] if k0 is not None else 0:x} when injected)")
        return
    # The detecting cycle: the first latch after the injection (a cycle that began before it but ended after
    # it may read it).
    k = next((j for j in range(k0, len(r.rows)) if r.faults[j] and not r.faults[j - 1]), None)
    t_from = f["t1"] if f["kind"] == "stop-controller" else f["t0"]
    if f["kind"] == "stop-controller":
        # The gaps after the resume; the stop itself is the fault, not a stall.
        # The host's delay in running it again after SIGCONT counts as a stall, like the gaps after it.
        resume = next((j for j in range(k0, len(r.rows)) if r.t[j] >= f["t1"]), len(r.rows) - 1)
        after = [r.t[j] - r.t[j - 1] for j in range(resume + 1, (k or resume) + 1)]
        loop_gap, bench_gap = max(after + [r.t[resume] - f["t1"]]), 0.0
    else:
        t_end = r.t[k] if k is not None else f["t0"] + latency + 1.0
        loop_gap, bench_gap = gaps.largest(f["t0"] - 0.05, t_end)
        if f["kind"] == "stop-bench":
            bench_gap = 0.0  # the bench's stop is the fault
        elif f["kind"] == "rx-corrupt":
            bench_gap += gaps.forgiven(f["t0"], t_end)  # they shift the watchdog's expiry
    bound = latency + loop_gap + bench_gap
    s["bound"] = max(s["bound"], bound)
    # A span the bench spent stalled (its ticks forgiven) injected less than planned.
    effective = f["t1"] - f["t0"] - (gaps.forgiven(f["t0"], f["t1"]) if "stop" not in f["kind"] else 0.0)
    if k is None or r.t[k] > t_from + bound:
        if effective < shortest:
            s["short"] += 1
            print(f"  {label}: not detected; not required: {effective * 1e3:.0f} ms in force, shorter than "
                  f"{shortest * 1e3:.0f} ms (the bench stalled)")
            return
        fail(f"{label}: not detected within {bound * 1e3:.1f} ms ({why} {latency * 1e3:.0f} ms + stalls, loop "
             f"{loop_gap * 1e3:.1f} ms + bench {bench_gap * 1e3:.1f} ms)" +
             (f"; the next fault latched {(r.t[k] - t_from) * 1e3:.0f} ms after" if k is not None else ""))
        return
    # The bits latched from the detection to the operator's reset (the first waiting row after it).
    reset = next((j for j in range(k, len(r.rows)) if r.state[j] == int(WAITING)), len(r.rows))
    latched = 0
    for j in range(k, reset):
        latched |= r.faults[j]
    dt = r.t[k] - t_from
    s["detected"].append(dt)
    (ok if latched & bits else fail)(
        f"{label}: detected {dt * 1e3:.1f} ms {'after SIGCONT' if f['kind'] == 'stop-controller' else 'after'} "
        f"(bound {bound * 1e3:.1f} ms: {why}), latched 0x{latched:x} "
        f"({', '.join(n for n, b in fault_bits.BITS.items() if latched & b)}), expected one of 0x{bits:x}")


def judge_watchdog(r, f, sc, stats, gaps):
    """The controller stopped: the drivers' setpoint watchdog zeroes the coils (below 1 % of their current
    before the stop) within watchdog_cycles periods + a tick + 5 L/R + the bench's forgiven stalls and its
    largest tick gap (hil.kill's and hil.flood's bound), while the controller is still stopped."""
    s = stats.setdefault("watchdog", {"n": 0, "ok": [], "unjudged": 0, "bound": 0.0})
    s["n"] += 1
    # The bench's truth from 0.3 s before the stop to its end.
    lo, hi = bisect.bisect_left(r.bench_ticks, f["t0"] - 0.3), bisect.bisect_right(r.bench_ticks, f["t1"])
    truth = list(zip(r.bench_ticks[lo:hi], r.truth[lo:hi]))
    coils = [c for c in r.truth[0] if re.fullmatch(r"i\d+_a", c)] if r.truth else []
    before = [max(abs(float(row[c])) for c in coils) for tb, row in truth if f["t0"] - 0.3 <= tb < f["t0"]]
    if not coils or not before or max(before) < 0.05:
        s["unjudged"] += 1
        print(f"  stop-controller at {f['t0']:.3f} s: no coil current before the stop to see fall")
        return
    i0 = max(before)
    tau = max(L / R for L, R in zip(sc["bench"]["coil_inductance_h"], sc["bench"]["coil_resistance_ohm"]))
    wd = sc["can"]["watchdog_cycles"] / sc["loop"]["rate_hz"]
    off = next((tb for tb, row in truth if tb >= f["t0"] and all(abs(float(row[c])) <= 0.01 * i0 for c in coils)),
               None)
    t_end = off if off is not None else f["t1"]
    _, bench_gap = gaps.largest(f["t0"], t_end)
    bound = wd + BENCH_TICK_S + 5 * tau + gaps.forgiven(f["t0"], t_end) + bench_gap
    s["bound"] = max(s["bound"], bound)
    if bound >= f["t1"] - f["t0"]:
        s["unjudged"] += 1
        print(f"  stop-controller at {f['t0']:.3f} s: the bound {bound * 1e3:.0f} ms outlasts the stop "
              f"({(f['t1'] - f['t0']) * 1e3:.0f} ms): the bench stalled")
        return
    dt = (off if off is not None else math.inf) - f["t0"]
    if dt <= bound:
        s["ok"].append(dt)
    (ok if dt <= bound else fail)(
        f"stop-controller at {f['t0']:.3f} s: coils below 1 % of {i0:.2f} A {dt * 1e3:.1f} ms after the stop "
        f"(bound {bound * 1e3:.1f} ms: watchdog {wd * 1e3:.0f} ms + a tick + 5 L/R + the bench's stalls), the "
        f"controller stopped for {(f['t1'] - f['t0']) * 1e3:.0f} ms")


def judge_memory(r, path):
    """VmRSS of the controller, sampled every 0.5 s: the largest sample after the reference (the first
    minute, or the first third of a shorter run) within 1 % of the reference. The loop allocates nothing
    after start (firmware's allocation tests), so whatever grows after the reference is a leak."""
    samples = []
    for line in open(path):
        parts = line.split()
        if len(parts) == 2:
            samples.append((r.loop_t(int(parts[0])), int(parts[1])))
    if not r.t or not samples:
        inconclusive("memory: no VmRSS sample of the controller")
        return None
    t_ref = min(MEMORY_REFERENCE_S, r.t[-1] / 3)
    after = [(t, kb) for t, kb in samples if t >= t_ref and t <= r.sigint_before]
    if len(after) < 2:
        inconclusive(f"memory: {len(after)} VmRSS samples after the reference at {t_ref:.0f} s")
        return None
    ref, peak, last = after[0][1], max(kb for _, kb in after), after[-1][1]
    (ok if peak <= ref * (1 + MEMORY_GROWTH) else fail)(
        f"memory: VmRSS {ref} kB at {after[0][0]:.0f} s, largest after it {peak} kB, at the end {last} kB "
        f"({len(samples)} samples; bound +{MEMORY_GROWTH:.0%}); first sample {samples[0][1]} kB")
    return ref, peak, last


def check_whole_csv(r):
    _, torn = whole_lines(r.path("ctrl.csv"))
    (ok if not torn else fail)(f"log: every row whole (newline-terminated), {len(r.rows)} rows")
    short = [k for k, row in enumerate(r.rows) if None in row.values() or None in row]
    (ok if not short else fail)(f"log: every row has every column ({len(short)} not)")


def report_table(stats, table):
    print("per fault kind: count, detected, masked (already faulted or not tracking when injected), not "
          "required (a stall shortened it), detection time min-max against the largest bound")
    for kind in sorted(stats):
        s = stats[kind]
        if kind == "watchdog":
            print(f"  drivers' watchdog while the controller is stopped: {s['n']} stops, {len(s['ok'])} judged"
                  + (f", coils off {min(s['ok']) * 1e3:.0f}-{max(s['ok']) * 1e3:.0f} ms" if s["ok"] else "")
                  + f" (bound up to {s['bound'] * 1e3:.0f} ms), {s['unjudged']} not judged")
            continue
        d = s["detected"]
        rng = f"{min(d) * 1e3:.1f}-{max(d) * 1e3:.1f} ms" if d else "-"
        print(f"  {kind:17s} {s['n']:4d} injected, {len(d):4d} detected, {s['masked']:3d} masked, {s['short']:3d} "
              f"not required; detection {rng} (bound up to {s['bound'] * 1e3:.1f} ms; {table[kind][2]})")


def check_chaos(r, plan):
    from .states import check_logs, check_shutdown  # the states case's log and shutdown checks
    faults = injections(r, plan)
    check_logs(r, sum(f["t1"] - f["t0"] for f in faults if f["kind"] == "stop-controller"))
    check_whole_csv(r)
    check_shutdown(r)
    judge_cycles(r.cap, r.rows, r.sc)
    table = kinds(r.sc)
    stats = {}
    gaps = Gaps(r)
    for f in faults:
        judge_fault(r, f, table, stats, gaps)
        if f["kind"] == "stop-controller":
            judge_watchdog(r, f, r.sc, stats, gaps)
    n_det = len(detections(r.rows))
    scheduled = sum(len(s.get("detected", [])) for k, s in stats.items() if k != "watchdog")
    print(f"faults latched in the run: {n_det} (the schedule's detected {scheduled}; the others came with the "
          f"random frame faults or a host stall, each judged above for its zero current)")
    memory = judge_memory(r, r.path("rss"))
    report_table(stats, table)
    rows_tracking = sum(1 for s in r.state if s == int(TRACKING))
    print(f"closed loop: {rows_tracking} of {len(r.rows)} cycles tracking over {r.t[-1] - r.t[0]:.1f} s; "
          f"{len(faults)} faults injected" + (f"; memory {memory[0]} -> {memory[2]} kB" if memory else ""))
    done()
