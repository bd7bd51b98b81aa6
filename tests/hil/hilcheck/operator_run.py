"""A run_pair --operator run of the states case: the operator's steps (the player's log) and the
controller's per-cycle columns on the loop's time axis, with the supervisor's states and the operator's
events as the case's joystick configuration and player write them (tests/hil/hil_test.sh, case states).

WORK holds NAME.dump (candump -L, CLOCK_REALTIME), NAME.ctrl.csv / .timing.csv / .out / .rc (the
controller's log, timing log, summary and exit status), NAME.player.log (the CLOCK_REALTIME instant of each
operator step, SIGINT included) and NAME.bench.out. Every instant is put on the loop's time axis with the
controller's epoch on CLOCK_REALTIME (its summary's "loop epoch" line).
"""
import os
import re

from .report import done, fail, ok
from .run import Run, scenario, setpoint_counts, summary_value


# SupervisorState (firmware/supervisor.hpp) in the CSV's state column.
WAITING, IDLE, TRACKING, HOLD, FAULT, SHUTDOWN = 1, 2, 3, 4, 5, 6
NMT_START, NMT_STOP, NMT_RESET = 0x01, 0x02, 0x81
DEADMAN_DOWN, DEADMAN_UP = "KEY:288:1", "KEY:288:0"
RESET_DOWN = "KEY:289:1"
RESET_UP = "KEY:289:0"
# The player's stick: raw 768 on 0..1023 centred at 512 with dead zone 0.05 (hil_test.sh, case states):
# (768 - 512) / (1023 - 512) = 256/511 of the half-range, less the dead zone, rescaled to 0..1.
DEFLECTION = (256.0 / 511.0 - 0.05) / 0.95
SLACK = 0.002  # [s] the player stamps its log just after the write: a cycle may read the event a moment before


class OperatorRun(Run):
    """A run_pair --operator run (run.Run: capture, log, summaries, clocks) with the operator's steps
    and per-cycle columns on the loop's time axis."""

    def __init__(self, work, name, scenario_path, exit_status):
        self.work = work
        self.sc = scenario(scenario_path)
        self.period = 1.0 / self.sc["loop"]["rate_hz"]
        self.vmax = self.sc["limits"]["max_speed_mps"]
        out_path = os.path.join(work, name + ".ctrl.out")
        self.out = open(out_path).read()
        rc = open(os.path.join(work, name + ".ctrl.rc")).read().split()[1]
        (ok if rc == exit_status else fail)(f"{name}: controller exit status {rc} after SIGINT, expected {exit_status}")
        epoch = summary_value(out_path, "loop epoch")
        if epoch is None or "CLOCK_REALTIME" not in epoch:
            fail(f"{name}: no loop epoch on CLOCK_REALTIME in the controller's summary")
            print(self.out)
            done()
        super().__init__(work, name)
        self.steps = []
        self.sigint_before = self.sigint_after = None
        for line in open(self.path("player.log")):
            parts = line.split()
            if parts[1] == "sigint":
                self.sigint_before, self.sigint_after = self.loop_t(int(parts[2])), self.loop_t(int(parts[0]))
            if parts[1] not in ("start", "go"):
                self.steps.append((self.loop_t(int(parts[0])), parts[1]))
        if self.sigint_before is None:
            fail(f"{name}: the operator's SIGINT was not sent (the controller had already ended)")
            print(self.out)
            done()
        rows = self.rows
        self.t = [float(r["t_s"]) for r in rows]
        self.state = [int(r["state"]) for r in rows]
        self.faults = [int(r["faults"]) for r in rows]
        self.yd = [float(r["yd0_m"]) for r in rows]
        self.y = [float(r["yhat0_m"]) for r in rows]  # the position the law used (no truth on the CAN HAL)
        self.current = [[float(r[k]) for k in r if re.fullmatch(r"i\d+_a", k)] for r in rows]
        cap = [(self.capture_to_loop(ts), i, d) for ts, i, d in self.frames]
        self.cap = cap
        self.sp = [(tt, setpoint_counts(d)) for tt, i, d in cap if 0x201 <= i <= 0x204 and len(d) == 8]
        self.syncs = [tt for tt, i, _ in cap if i == 0x080]

    def path(self, what):
        return os.path.join(self.work, f"{self.name}.{what}")

    def loop_t(self, realtime_ns):
        return self.capture_to_loop(realtime_ns * 1e-9)

    def step_times(self, what):
        return [t for t, w in self.steps if w == what]

    def first(self, cond, after):
        return next((k for k in range(len(self.rows)) if self.t[k] >= after - SLACK and cond(k)), None)

    def gap_before(self, k, span=0.5):
        """The largest gap between the cycles in the span before row k: a stall delays detection by it."""
        ts = [x for x in self.t if self.t[k] - span <= x <= self.t[k]]
        return max((b - a for a, b in zip(ts, ts[1:])), default=self.period)

    def transition(self, label, cause_t, to_state):
        """The first cycle in to_state after the operator's step; it must react within one period plus the
        largest cycle gap (the first cycle that reads the event)."""
        k = self.first(lambda j: self.state[j] == to_state, cause_t)
        if k is None:
            fail(f"{self.name}: {label}: never reached state {to_state}")
            return None
        bound = self.period + self.gap_before(k)
        (ok if -SLACK <= self.t[k] - cause_t <= bound else fail)(
            f"{self.name}: {label}: state {self.state[k - 1]} -> {to_state} {(self.t[k] - cause_t) * 1e3:.1f} ms "
            f"after the operator (bound {bound * 1e3:.1f} ms: a period + the largest cycle gap)")
        return k

    def sequence(self):
        """States with runs collapsed."""
        s = self.state
        return [x for k, x in enumerate(s) if k == 0 or x != s[k - 1]]

    def check_sequence_is(self, want):
        """The run went through want, after waiting for the drivers or not."""
        seq = self.sequence()
        (ok if seq in (want, [WAITING] + want) else fail)(f"state sequence {seq} (expected [1,] {want})")


def zero(counts):
    return all(v == 0 for v in counts)
