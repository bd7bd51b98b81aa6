"""hil.supervisor_faults: the supervisor's position, pre-operational and E2E faults injected through the
bench, one run each: detected within the derived latency, first, alone, and the safe state within 2 cycles.

  hil_check.py supervisor_faults WORK SCENARIO T SHIFT_M BURST_S NODE
"""
import math
import os
import re

from . import fault_bits
from .e2e import e2e_ok
from .report import done, fail, inconclusive, ok
from .run import (BENCH_TICK_S, SYNC_ID, TRACKING, Run, explain_fault, first_all_zero_after, latched_faults, scenario,
                  setpoint_counts, summary_value, unexpected_fault)

NMT_PRE_OPERATIONAL = 0x7F   # heartbeat state byte (docs/can-protocol.md)
# [supervisor] defaults (firmware/config/supervisor_config.hpp) where the scenario leaves them out.
E2E_FAULT_COUNT_DEFAULT = 10
E2E_WINDOW_S_DEFAULT = 1.0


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
    label = run.name if run.name == fault_bits.NAMES[bit] else f"{run.name}: {fault_bits.NAMES[bit]}"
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
    (ok if latched & bit and fault_bits.NAMES[bit] in summary else fail)(f"{label}: summary 'faults latched {summary}'")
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
    check_injected_fault(run, fault_bits.POSITION_OUTSIDE, run.bench_to_loop(t_bench), latency, why)
    check_only_fault(work, "outside", fault_bits.POSITION_OUTSIDE)

    run = Run(work, "nan")
    m = re.search(r"bench tracker faults: offset (\d+) nan (\d+)", run.bench_out)
    (ok if m and int(m.group(2)) > 0 else fail)(f"nan: the bench sent {m.group(2) if m else '?'} NaN datagrams")
    pos = summary_value(run.ctrl_out, "position") or ""
    nf = re.search(r"(\d+) non-finite", pos)
    (ok if nf and int(nf.group(1)) > 0 else fail)(f"nan: controller's position source: {pos}")
    # The non-finite bit alone: a NaN coordinate is not also "outside the workspace".
    check_injected_fault(run, fault_bits.POSITION_NON_FINITE, run.bench_to_loop(t_bench), latency, why)
    check_only_fault(work, "nan", fault_bits.POSITION_NON_FINITE)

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
    detected = check_injected_fault(run, fault_bits.NOT_OPERATIONAL, t_inject,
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
    check_only_fault(work, "preop", fault_bits.NOT_OPERATIONAL)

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
    t_det = check_injected_fault(run, fault_bits.E2E, t_inject, fill + BENCH_TICK_S + period,
                                 f"{n} failures at {channels} per {status_period * 1e3:.0f} ms + tick + loop period",
                                 after_deadline=(fault_bits.HEARTBEAT, hb_deadline))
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
    k = run.first_row(fault_bits.HEARTBEAT)
    if t_det is not None and k is not None:
        print(f"  e2e: the heartbeat fault latched too, {(float(run.rows[k]['t_s']) - t_det) * 1e3:.1f} ms after the "
              f"E2E fault (the burst, {burst_s:g} s, outlasts the heartbeat timeout, {timeout:g} s)")
    done()
