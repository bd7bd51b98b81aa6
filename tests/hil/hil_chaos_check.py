#!/usr/bin/python3
"""Judges a chaos run of tests/hil/hil_test.sh (hil.chaos, chaos-long): hilcheck/chaos.py on the run
"chaos" in WORK (the operator's run, hilcheck/operator_run.py), with the plan chaos_schedule.py wrote.

  hil_chaos_check.py WORK SCENARIO PLAN.json

The fault bits come from HIL_FAULT_BITS as for hil_check.py. Exit status: 0 passed, 1 failed, 77 not judged.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilcheck import chaos  # noqa: E402
from hilcheck.operator_run import OperatorRun  # noqa: E402


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    work, scenario_path, plan_path = sys.argv[1:]
    with open(plan_path) as f:
        plan = json.load(f)
    # The run latched faults (the schedule's), so its verdict is faulted: exit status 5
    # (firmware/run_summary.cpp exit_status()), after the operator's SIGINT.
    chaos.check_chaos(OperatorRun(work, "chaos", scenario_path, "5"), plan)


if __name__ == "__main__":
    main()
