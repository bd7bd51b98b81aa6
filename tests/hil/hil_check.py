#!/usr/bin/python3
"""Judges the outputs of one host-in-the-loop run (tests/hil/hil_test.sh); the judgements are in hilcheck/,
one module per case, on the reader of a run in hilcheck/run.py.

  hil_check.py tracking  WORK NAME SIM_CSV
  hil_check.py dbc       WORK NAME DBC_FILE
  hil_check.py kill      WORK NAME SCENARIO
  hil_check.py heartbeat WORK NAME SCENARIO NODE
  hil_check.py faults    WORK NAME SIM_CSV
  hil_check.py bench_faults WORK SCENARIO
  hil_check.py supervisor_faults WORK SCENARIO T SHIFT_M BURST_S NODE
  hil_check.py bad_input WORK
  hil_check.py foreign_sender WORK
  hil_check.py igtl      WORK SIM_CSV RESTART_AT_S STALE_FOR_S RECOVER_FOR_S
  hil_check.py tracker_clock WORK SIM_CSV OFFSET_S DRIFT_PPM STEP_AT_S STEP_S
  hil_check.py fault_bits                 the fault bits as the checkers load them (ctest hil.fault_bits)

WORK/NAME.* are the run's outputs (hilcheck/run.py). Bounds are derived from the scenario's numbers; each
check prints what it measured. The fault bits are the table the build writes from firmware/supervisor.hpp,
named by the environment variable HIL_FAULT_BITS (hil_test.sh sets it: BUILD_DIR/tests/hil/fault_bits.json).
Exit status: 0 passed, 1 failed, 77 not judged (a stall of this host broke a precondition).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilcheck import (bad_input, bench_faults, dbc, fault_bits, faults, foreign_sender, heartbeat,  # noqa: E402
                      igtl, kill, supervisor_faults, tracker_clock, tracking)

CASES = {
    "tracking": tracking.case_tracking,
    "dbc": dbc.case_dbc,
    "kill": kill.case_kill,
    "heartbeat": lambda work, name, scenario, node: heartbeat.case_heartbeat(work, name, scenario, int(node)),
    "faults": faults.case_faults,
    "bench_faults": bench_faults.case_bench_faults,
    "supervisor_faults": supervisor_faults.case_supervisor_faults,
    "bad_input": bad_input.case_bad_input,
    "foreign_sender": foreign_sender.case_foreign_sender,
    "igtl": igtl.case_igtl,
    "tracker_clock": tracker_clock.case_tracker_clock,
    "fault_bits": fault_bits.case_fault_bits,
}


def main():
    case, args = sys.argv[1], sys.argv[2:]
    if case not in CASES:
        sys.exit(f"unknown case {case}")
    CASES[case](*args)


if __name__ == "__main__":
    main()
