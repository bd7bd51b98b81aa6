#!/usr/bin/python3
"""The chaos judge (hilcheck/chaos.py) can fail: a capture and a log written here by the protocol's layout
(docs/can-protocol.md), one setpoint frame and one SYNC a cycle, pass; each edited to break one invariant
fails (current after a detection, a NaN in the log, a coil over its limit, a gradient over the cap), and a
capture that lost a SYNC is not judged. Run by ctest as hil.chaos_judge (HIL_FAULT_BITS set)."""
import io
import os
import sys
import tempfile
import unittest
from contextlib import redirect_stdout

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
from hilcheck import chaos, report  # noqa: E402
from hilcheck.e2e import e2e_ok  # noqa: E402
from hilcheck.run import read_dump  # noqa: E402
from hilcheck.scenario import scenario  # noqa: E402

sys.path.insert(0, os.path.join(here, "..", "..", "drivers", "tests"))
from e2e_reference import e2e_crc  # noqa: E402

SCENARIO = scenario(os.path.join(here, "..", "..", "config", "hil_feasible_eq29_1d.toml"))
PERIOD_S = 0.005
TRACKING, FAULT, WAITING, IDLE = 3, 5, 1, 2
FAULT_AT, REARM_AT, CYCLES = 30, 70, 90
# 1 A on coil 0 and -1 A on coil 1: A i = 2.5e-3 + 2.5e-3 = 5e-3 T/m, half the cap, within the 5 A limits.
LIVE_A = (1.0, -1.0)


def setpoint(counter, currents_a):
    """SETPOINT_G1: four signed 12-bit counts of 0.01 A, the counter in byte 6, the CRC in byte 7."""
    v = 0
    for slot, a in enumerate(list(currents_a) + [0.0] * (4 - len(currents_a))):
        v |= (round(a / 0.01) & 0xFFF) << (12 * slot)
    payload = bytearray(v.to_bytes(6, "little") + bytes([counter, 0]))
    payload[7] = e2e_crc(0x201, payload)
    assert e2e_ok(0x201, payload)
    return bytes(payload)


def run(edit_cycle=None, edit_currents=None, drop_sync=None, nan_row=None, zero_from=FAULT_AT):
    """(capture lines, log rows) of a run: tracking, a fault latched at FAULT_AT (zero setpoints from
    zero_from), the operator's reset, tracking again from REARM_AT."""
    lines, rows = [], []
    for k in range(CYCLES):
        t = 1000.0 + k * PERIOD_S
        faulted = FAULT_AT <= k < REARM_AT - 10
        state = TRACKING if k < FAULT_AT or k >= REARM_AT else FAULT if faulted else WAITING if k < REARM_AT - 5 else IDLE
        currents = LIVE_A if state == TRACKING else (0.0, 0.0)
        wire = LIVE_A if k < zero_from or k >= REARM_AT else (0.0, 0.0)
        if k == edit_cycle:
            wire = edit_currents
        counter = k % 15
        lines.append(f"({t:.6f}) vcan0 201#{setpoint(counter, wire).hex().upper()}")
        if k != drop_sync:
            lines.append(f"({t + 1e-4:.6f}) vcan0 080#{counter:02X}")
        rows.append({"t_s": f"{k * PERIOD_S:.6f}", "yhat0_m": "nan" if k == nan_row else "1e-05",
                     "state": str(state), "faults": "4" if faulted else "0",
                     "i0_a": f"{currents[0]:.6g}", "i1_a": f"{currents[1]:.6g}"})
    return lines, rows


def verdict(lines, rows):
    """What judge_cycles says of the run: 0 passed, 1 failed, 77 not judged (report.done()'s statuses)."""
    report.failures.clear()
    report.inconclusive_reasons.clear()
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "run.dump")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        cap = read_dump(path)  # the judge's own reader of candump -L
    with redirect_stdout(io.StringIO()) as out:
        chaos.judge_cycles(cap, rows, SCENARIO)
    if report.inconclusive_reasons:
        return report.INCONCLUSIVE, out.getvalue()
    return (1 if report.failures else 0), out.getvalue()


class ChaosJudge(unittest.TestCase):
    def assertVerdict(self, want, run_):
        got, out = verdict(*run_)
        self.assertEqual(got, want, out)

    def test_the_unedited_run_passes(self):
        self.assertVerdict(0, run())

    def test_zero_in_the_cycle_after_the_detection_passes(self):
        # The detecting cycle may have written its frames before it latched: the next one must be zero.
        self.assertVerdict(0, run(zero_from=FAULT_AT + 1))

    def test_zero_two_cycles_after_the_detection_fails(self):
        self.assertVerdict(1, run(zero_from=FAULT_AT + 2))

    def test_a_nonzero_setpoint_after_the_detection_fails(self):
        # Cycle FAULT_AT + 20 is faulted, before the re-arm: the controller must not command current.
        self.assertVerdict(1, run(edit_cycle=FAULT_AT + 20, edit_currents=(0.01, 0.0)))

    def test_a_nan_in_the_log_fails(self):
        self.assertVerdict(1, run(nan_row=10))

    def test_a_coil_over_its_limit_fails(self):
        # 5.01 A on both coils: A i = 0 (within the cap), but over the 5 A limit of each.
        self.assertVerdict(1, run(edit_cycle=10, edit_currents=(5.01, 5.01)))

    def test_a_gradient_over_the_cap_fails(self):
        # 2.01 A and -2.01 A: A i = 2 x 2.5e-3 x 2.01 = 0.01005 T/m, over the 1e-2 cap by more than the
        # rounding (2 x 2.5e-3 x 0.005 A = 2.5e-5 T/m); each coil within its limit.
        self.assertVerdict(1, run(edit_cycle=10, edit_currents=(2.01, -2.01)))

    def test_the_cap_itself_passes(self):
        # 2 A and -2 A: exactly the cap.
        self.assertVerdict(0, run(edit_cycle=10, edit_currents=(2.0, -2.0)))

    def test_a_capture_missing_a_sync_is_not_judged(self):
        self.assertVerdict(report.INCONCLUSIVE, run(drop_sync=50))


if __name__ == "__main__":
    unittest.main()
