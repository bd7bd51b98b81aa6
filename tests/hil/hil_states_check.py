#!/usr/bin/python3
"""Judges the states case of tests/hil/hil_test.sh: the supervisor's states driven by the evdev operator
(hilcheck/states.py, on the operator's run in hilcheck/operator_run.py).

  hil_states_check.py sequence WORK SCENARIO            the run "states": arm, stick, hold, arm, device gone,
                                                        SIGINT
  hil_states_check.py reset    WORK SCENARIO SILENT_S   the run "reset": the bench silent from bench time
                                                        SILENT_S (fault), refused and accepted reset, re-arm
  hil_states_check.py flood    WORK SCENARIO AT FOR     the run "flood" (hil.flood): a babbling node from
                                                        bench time AT for FOR seconds, the reset, re-arm

The fault bits come from HIL_FAULT_BITS as for hil_check.py. Exit status: 0 passed, 1 failed, 77 not judged.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilcheck import flood, states  # noqa: E402
from hilcheck.operator_run import OperatorRun  # noqa: E402


def main():
    mode, work, scenario_path, extra = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    if mode == "sequence":
        # The exit status of each verdict (firmware/run_summary.cpp exit_status()): the operator's SIGINT
        # ends a run without a fault as interrupted (8); the reset run's fault stays its verdict (faulted, 5).
        states.check_sequence(OperatorRun(work, "states", scenario_path, "8"))
    elif mode == "reset":
        states.check_reset(OperatorRun(work, "reset", scenario_path, "5"), float(extra[0]))
    elif mode == "flood":
        flood.check_flood(OperatorRun(work, "flood", scenario_path, "5"), float(extra[0]), float(extra[1]))
    else:
        sys.exit(f"unknown mode {mode}")


if __name__ == "__main__":
    main()
