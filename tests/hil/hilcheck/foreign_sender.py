"""hil.foreign_sender: a second sender on the controller's setpoint identifier (tests/hil/forger.py, the
forged payload FORGED on 0x201, with no valid E2E trailer), started before the controller (run "before":
every 10 ms) and while it tracks (run "after": one frame once the controller has commanded current for
0.2 s). Either way the controller latches "foreign-sender" and commands zero current; the
drivers reject the forged frames by their CRC.

  hil_check.py foreign_sender WORK
"""
import os

from . import fault_bits
from .report import done, fail, inconclusive, ok
from .run import SYNC_ID, Run, setpoint_counts, summary_value

FORGED_ID = 0x201
FORGED = bytes.fromhex("DEADBEEFDEADBEEF")
SETPOINT_IDS = range(0x201, 0x205)
SLACK = 0.002  # [s] the capture's stamp against the cycle's clock read
FOREIGN_NAME = "foreign-sender"
# SupervisorState (firmware/supervisor.hpp) in the CSV's state column: latched until the run's end, which
# is the shutdown cycle(s).
TRACKING, FAULT, SHUTDOWN = 3, 5, 6


def zero(d):
    return all(c == 0 for c in setpoint_counts(d))


def common(run, name):
    """What both runs must show: the fault latched and named, the forged frames counted, exit 5."""
    bit = fault_bits.BITS.get(FOREIGN_NAME)
    if bit is None:
        fail(f"the firmware names no fault bit {FOREIGN_NAME!r}")
        done()
    out = open(run.ctrl_out).read()
    latched = summary_value(run.ctrl_out, "faults latched") or ""
    (ok if FOREIGN_NAME in latched else fail)(f"{name}: summary: faults latched {latched}")
    counted = summary_value(run.ctrl_out, "can foreign sender") or ""
    n = int(counted.split()[0]) if counted else 0
    forged = [t for t, i, d in run.frames if i == FORGED_ID and d == FORGED]
    (ok if forged and 1 <= n <= len(forged) and "newest 0x201" in counted else fail)(
        f"{name}: summary: can foreign sender {counted!r}; {len(forged)} forged frame(s) in the capture")
    rc = open(os.path.join(run.work, name + ".ctrl.rc")).read().split()[1]
    (ok if rc == "5" else fail)(f"{name}: exit status {rc} (5: faulted)")
    e2e = [line for line in run.bench_out.splitlines() if "e2e" in line.lower()]
    print(f"{name}: bench: " + "; ".join(e2e[:3]))
    return bit, forged, out


def own_setpoints(run):
    return [(t, d) for t, i, d in run.frames if i in SETPOINT_IDS and len(d) == 8 and d != FORGED]


def check_before(work):
    run = Run(work, "before")
    run.work = work
    bit, forged, _ = common(run, "before")
    # The controller's socket sees only what is sent after it opened, shortly before the loop's first
    # cycle: the fault latches in the cycle that reads the first forged frame at or after that cycle (or
    # earlier, one that came after the socket opened), while the drivers are still being started.
    t = [float(r["t_s"]) for r in run.rows]
    after_start = [run.capture_to_loop(x) for x in forged if run.capture_to_loop(x) >= t[0] - SLACK]
    if not after_start:
        fail("before: no forged frame after the controller's first cycle")
        done()
    j_read = next((j for j in range(len(t)) if t[j] >= after_start[0] + SLACK), len(t) - 1)
    k = next((j for j, r in enumerate(run.rows) if int(r["faults"]) & bit), None)
    (ok if k is not None and k <= j_read else fail)(
        f"before: latched in cycle {k} at {t[k] if k is not None else float('nan'):.4f} s; the first forged "
        f"frame after the first cycle at {after_start[0]:.4f} s, read by cycle {j_read} at the latest")
    # Arming needs the drivers up and the operator's deadman; a host that stalls the forger for that long
    # lets the controller arm first, which is right while no forged frame has come. Not after one.
    armed_after = [j for j in range(j_read, len(t)) if int(run.rows[j]["state"]) == TRACKING]
    armed = sum(1 for r in run.rows if int(r["state"]) == TRACKING)
    (ok if not armed_after else fail)(
        f"before: not armed from the first forged frame on ({armed} tracking cycles before it)")
    left = [j for j in range(k or 0, len(t)) if int(run.rows[j]["state"]) not in (FAULT, SHUTDOWN)]
    (ok if k is not None and not left else fail)(f"before: latched from then to the end ({len(left)} cycles not)")
    sp = own_setpoints(run)
    t_fault = run.loop_to_capture(t[k]) if k is not None else float("inf")
    z = next((ts for ts, d in sp if ts >= t_fault - SLACK and zero(d)), None)
    syncs = sum(1 for ts, i, _ in run.frames if i == SYNC_ID and z is not None and t_fault <= ts < z)
    later = [ts for ts, d in sp if z is not None and ts >= z and not zero(d)]
    (ok if z is not None and syncs <= 2 and not later else fail)(
        f"before: zero current {syncs} cycle(s) after the fault (bound 2), every setpoint zero from then on "
        f"({len(later)} not)")


def check_after(work):
    run = Run(work, "after")
    run.work = work
    if "exit 0" not in open(os.path.join(work, "after.forger.log")).read():
        inconclusive("after: the controller never commanded current for 0.2 s within 10 s (the forger sent nothing)")
        done()
    bit, forged, _ = common(run, "after")
    if not forged:
        done()
    tf = run.capture_to_loop(forged[0])
    t = [float(r["t_s"]) for r in run.rows]
    k = next((j for j, r in enumerate(run.rows) if int(r["faults"]) & bit), None)
    sp = own_setpoints(run)
    before = [d for ts, d in sp if forged[0] - 1.0 < ts < forged[0]]
    (ok if any(not zero(d) for d in before) else fail)(
        f"after: the controller commanded current in the second before the forged frame ({len(before)} frames)")
    earlier = [j for j in range(len(run.rows)) if t[j] < tf - SLACK and int(run.rows[j]["faults"]) != 0]
    (ok if not earlier else fail)(f"after: no fault before the forged frame ({len(earlier)} cycles with one)")
    if k is None:
        fail("after: the fault never latched")
        done()
    # The cycle that reads the frame latches: the first whose poll of the bus comes after its arrival. A
    # poll follows its cycle's clock read (the row's t), so that is the last cycle starting before the
    # arrival or the first starting after it; SLACK either way for the capture's clock against the loop's.
    lo = max((j for j in range(len(t)) if t[j] < tf - SLACK), default=0)
    hi = next((j for j in range(len(t)) if t[j] >= tf + SLACK), len(t) - 1)
    (ok if lo <= k <= hi else fail)(
        f"after: latched in cycle {k} at {t[k]:.4f} s, forged frame at {tf:.4f} s (the cycle reading it: "
        f"{lo} to {hi})")
    t_fault = run.loop_to_capture(t[k])
    z = next((ts for ts, d in sp if ts >= t_fault - SLACK and zero(d)), None)
    syncs = sum(1 for ts, i, _ in run.frames if i == SYNC_ID and z is not None and t_fault <= ts < z)
    (ok if z is not None and syncs <= 2 else fail)(f"after: zero current {syncs} cycle(s) after the fault (bound 2)")
    late = [ts for ts, d in sp if z is not None and ts >= z and not zero(d)]
    (ok if z is not None and not late else fail)(f"after: every setpoint zero from then on ({len(late)} not)")
    left = [j for j in range(k, len(t)) if int(run.rows[j]["state"]) not in (FAULT, SHUTDOWN)]
    (ok if not left else fail)(f"after: latched to the end ({len(t) - k} cycles; {len(left)} not)")


def case_foreign_sender(work):
    check_before(work)
    check_after(work)
    done()
