"""hil.bad_input: a missing interface is refused by name; the interface going down mid-run is a bus fault,
the safe state and a clean exit with the faulted verdict's status; an operator who never holds the deadman
is a run that never armed, with its status and its reason.

  hil_check.py bad_input WORK
"""
import os
import re

from . import fault_bits
from .report import done, fail, ok
from .run import Run, check_no_fault, latched_faults, read_csv, summary_value

# The exit status of each verdict (firmware/run_summary.cpp exit_status(); README.md, Running).
FAULTED, NEVER_ARMED = "5", "6"


def case_bad_input(work):
    out = open(os.path.join(work, "missing.out")).read()
    rc = open(os.path.join(work, "missing.rc")).read().split()[1]
    (ok if rc != "0" else fail)(f"missing interface: exit status {rc}")
    named = [l for l in out.splitlines() if "vcan9" in l]
    (ok if named else fail)(f"missing interface: message names it: {named[0] if named else out.strip()}")
    rc = open(os.path.join(work, "down.ctrl.rc")).read().split()[1]
    (ok if rc == FAULTED else fail)(f"interface down mid-run: controller exit status {rc}, the faulted verdict's "
                                    f"{FAULTED} (no crash)")
    ctrl_out = open(os.path.join(work, "down.ctrl.out")).read()
    f = latched_faults(work, "down")
    (ok if f is not None and f & fault_bits.BUS else fail)(
        f"interface down: faults latched {summary_value(os.path.join(work, 'down.ctrl.out'), 'faults latched')}")
    (ok if "interface_down 1" in ctrl_out else fail)("interface down reported in the link summary")
    ctrl = read_csv(os.path.join(work, "down.ctrl.csv"))
    faulted = [r for r in ctrl if int(r["faults"]) & fault_bits.BUS]
    nonzero = [r for r in faulted if any(float(r[k]) != 0.0 for k in r if re.fullmatch(r"i\d+_a", k))]
    (ok if faulted and not nonzero else fail)(
        f"after the bus fault {len(faulted)} cycles, {len(nonzero)} with a non-zero current command")
    check_never_armed(work)
    done()


def check_never_armed(work):
    """The idle run: the scripted operator never holds the deadman for its 2 s."""
    run = Run(work, "idle")
    check_no_fault(work, "idle", "the operator never armed")
    closed = [r for r in run.rows if r["state"] in ("3", "4")]
    (ok if not closed else fail)(f"idle: {len(closed)} closed-loop cycles")
    verdict = summary_value(run.ctrl_out, "verdict") or ""
    (ok if verdict.startswith("never armed:") and "the deadman was not held" in verdict else fail)(
        f"idle: verdict {verdict!r}")
    rc = open(os.path.join(work, "idle.ctrl.rc")).read().split()[1]
    (ok if rc == NEVER_ARMED else fail)(f"idle: controller exit status {rc}, the never-armed verdict's {NEVER_ARMED}")
