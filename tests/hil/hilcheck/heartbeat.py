"""hil.heartbeat: a node's heartbeat stops; zero current within 2 cycles of the timeout, latched.

  hil_check.py heartbeat WORK NAME SCENARIO NODE
"""
import os

from . import fault_bits
from .report import done, fail, ok
from .run import Run, explain_fault, latched_faults, read_csv, read_dump, scenario, setpoint_counts, summary_value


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
    (ok if f is not None and f & fault_bits.HEARTBEAT else fail)(
        f"controller summary: faults latched {summary_value(os.path.join(work, name + '.ctrl.out'), 'faults latched')}")
    ctrl = read_csv(os.path.join(work, name + ".ctrl.csv"))
    (ok if ctrl and int(ctrl[-1]["faults"]) & fault_bits.HEARTBEAT else fail)(
        f"controller CSV: last row faults = {ctrl[-1]['faults'] if ctrl else '?'}")
    done()
