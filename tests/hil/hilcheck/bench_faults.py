"""hil.bench_faults: the bench's own fault injection, one run each: over-temperature (run 'overtemp'), a
bus-off burst ('busoff'), the position stream stopped ('stale').

  hil_check.py bench_faults WORK SCENARIO
"""
import os
import re

from . import fault_bits
from .report import done, fail, ok
from .run import (explain_fault, first_all_zero_after, gap_before_row, latched_faults, read_csv, read_dump, scenario,
                  summary_value)


def case_bench_faults(work, scenario_path):
    sc = scenario(scenario_path)
    period = 1.0 / sc["loop"]["rate_hz"]
    bits = {"overtemp": fault_bits.DRIVER_EMERGENCY, "busoff": fault_bits.HEARTBEAT,
            "stale": fault_bits.POSITION_STALE | fault_bits.ESTIMATOR}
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
        gap = gap_before_row(rows, first, period)
        bound = timeout + 2 * period + gap
        (ok if t_stop <= t_fault <= t_stop + bound else fail)(
            f"stale position: stream stopped at loop time {t_stop:.3f} s, fault 0x{int(rows[first]['faults']):x} "
            f"{(t_fault - t_stop) * 1e3:.1f} ms later (bound {bound * 1e3:.1f} ms: timeout {timeout * 1e3:.0f} ms "
            f"+ 2 periods + largest cycle gap {gap * 1e3:.1f} ms)")
        if t_fault < t_stop:
            explain_fault(work, "stale")
    done()
