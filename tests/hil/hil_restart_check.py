#!/usr/bin/python3
"""Judges the restart case of tests/hil/hil_test.sh: a controller killed (SIGKILL) while tracking and
started again with the deadman still held comes up disarmed.

  hil_restart_check.py WORK SCENARIO

The first run (restart1) must have tracked with current before the kill (precondition). The second
(restart2, judged on the loop's time axis of its own log and on the bus): zero current in every cycle and
every setpoint frame it sent until the operator's fresh press, no closed-loop state before it, and
tracking within a period and the largest cycle gap after it. Exit status: 0 passed, 1 failed.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilcheck.operator_run import DEADMAN_DOWN, HOLD, TRACKING, OperatorRun, zero  # noqa: E402
from hilcheck.report import done, fail, ok  # noqa: E402
from hilcheck.run import read_csv, whole_lines  # noqa: E402


def main():
    work, scenario_path = sys.argv[1], sys.argv[2]
    path = os.path.join(work, "restart1.ctrl.csv")
    # SIGKILL can land inside a write: the killed run's last row may be torn anywhere (a row is whole only
    # with its newline, which the file then ends with), no other. read_csv leaves a torn last row out; a
    # torn row before it would lack columns (None) or its state.
    first = read_csv(path)
    _, cut = whole_lines(path)
    torn = [k for k, r in enumerate(first) if None in r.values() or not r.get("state")]
    (ok if not torn else fail)(
        f"restart1: every row whole but the last when the kill cut it ({'cut' if cut else 'not cut'}; "
        f"{len(torn)} other rows torn)")
    first = [r for k, r in enumerate(first) if k not in torn]
    tracked = [r for r in first if int(r["state"]) == TRACKING and any(
        float(v) != 0.0 for k, v in r.items() if k.startswith("i") and k.endswith("_a"))]
    (ok if tracked else fail)(f"restart1: tracked with current before the kill ({len(tracked)} cycles)")
    # The second run ends by the operator's SIGINT without a fault left latched: interrupted (8),
    # firmware/run_summary.cpp exit_status().
    run = OperatorRun(work, "restart2", scenario_path, "8")
    presses = run.step_times(DEADMAN_DOWN)
    # The presses: the first run's arming at 1.5 s, then the fresh one after the release.
    fresh = [t for t in presses if t > 0.0]
    if not fresh:
        fail("restart2: no fresh press on the second run's time axis")
        done()
    press = fresh[-1]
    before = [k for k in range(len(run.t)) if run.t[k] < press - 0.002]
    (ok if before else fail)(f"restart2: {len(before)} cycles before the fresh press")
    armed = [k for k in before if run.state[k] in (TRACKING, HOLD)]
    (ok if not armed else fail)(
        f"restart2: no closed-loop cycle before the fresh press" + (f" (first at {run.t[armed[0]]:.3f} s)" if armed else ""))
    live = [k for k in before if not zero(run.current[k])]
    (ok if not live else fail)(
        f"restart2: zero current commanded in every cycle before the fresh press" +
        (f" (not at {run.t[live[0]]:.3f} s: {run.current[live[0]]})" if live else ""))
    on_bus = [(t, c) for t, c in run.sp if 0.0 <= t < press - 0.002 and not zero(c)]
    sent = len([1 for t, _ in run.sp if 0.0 <= t < press - 0.002])
    (ok if sent and not on_bus else fail)(
        f"restart2: {sent} setpoint frames on the bus before the fresh press, all zero" +
        (f" (not at {on_bus[0][0]:.3f} s: {on_bus[0][1]})" if on_bus else ""))
    run.transition("the fresh press arms", press, TRACKING)
    done()


if __name__ == "__main__":
    main()
