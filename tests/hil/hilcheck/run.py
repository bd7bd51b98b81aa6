"""The reader of one run_pair run (tests/hil/hil_test.sh) that every case judges from: the candump capture,
the controller's log and summary, the bench's truth and counters, put on one time axis; and the helpers
that tell a fault nothing injected from one that a stall of this host explains.

WORK/NAME.dump is the candump -L capture, NAME.ctrl.csv / NAME.ctrl.out the controller's log and summary,
NAME.truth.csv / NAME.bench.out the bench's truth and counters.

Clocks: the capture is stamped on CLOCK_REALTIME, the controller's CSV (t_s) is loop time from its epoch on
CLOCK_MONOTONIC, and the bench's times (its options, the truth's t_s) count from its own epoch on
CLOCK_MONOTONIC. The controller's summary prints its epoch on both clocks and the bench prints its own,
which puts all three on one axis (class Run).
"""
import csv
import io
import os
import re

from . import fault_bits
from .report import fail, inconclusive, ok
from .scenario import scenario  # noqa: F401 (the cases import it from here)

TRACKING = "3"        # SupervisorState::kTracking in the CSV's state column
SYNC_ID = 0x080
E2E_COUNTER_MODULO = 15  # drivers/can/e2e.hpp: counters, the SYNC's among them, run 0..14
BENCH_TICK_S = 1e-3   # the bench's node/plant/tracker tick (bench/emulated_bench.hpp EmulatedBench::kTickNs)
BENCH_STALL_S = 5e-3  # a tick later than this is the bench's own stall, forgiven to its watchdogs (kStallNs)


def frames_by_cycle(cap, n_rows, ids):
    """The frames with an identifier in `ids` each logged cycle sent, [(SYNC counter, [(t, id, data)])] one
    per cycle: a cycle sends its frames and then its SYNC, from one socket, so the frames before a SYNC are
    its cycle's; the capture's order is the kernel's, exact, where its time stamps are not. (None, why)
    when the capture cannot name each frame's cycle: a SYNC lost (not one per logged row) or a counter that
    skips. Frames after the last SYNC belong to no logged cycle and are left out."""
    cycles, frames = [], []
    for t, i, d in cap:
        if i in ids:
            frames.append((t, i, d))
        elif i == SYNC_ID and len(d) == 1:
            cycles.append((d[0], frames))
            frames = []
    if len(cycles) != n_rows:
        return None, f"{len(cycles)} SYNC frames captured for {n_rows} logged cycles"
    skips = [k for k in range(1, len(cycles)) if cycles[k][0] != (cycles[k - 1][0] + 1) % E2E_COUNTER_MODULO]
    if skips:
        return None, f"the SYNC counter skips at {len(skips)} place(s), first after cycle {skips[0]}"
    return cycles, None


def read_dump(path):
    """[(t_s, id, bytes)] from a candump -L log."""
    frames = []
    pat = re.compile(r"^\((\d+\.\d+)\)\s+\S+\s+([0-9A-Fa-f]+)#(#?)([0-9A-Fa-f]*)")
    for line in open(path):
        m = pat.match(line)
        if not m:
            continue
        data = m.group(4)
        if m.group(3):  # FD: "##<flags><data>"
            data = data[1:]
        frames.append((float(m.group(1)), int(m.group(2), 16), bytes.fromhex(data)))
    return frames


def whole_lines(path):
    """The file's text up to its last newline, and whether anything followed it. A process killed inside a
    write leaves a last row cut anywhere (a row is whole only with its newline); the rows before it are
    whole, since a log is only ever appended to."""
    with open(path, newline="") as f:
        text = f.read()
    end = text.rfind("\n") + 1
    return text[:end], end < len(text)


def read_csv(path):
    """The whole rows of a CSV log; a torn last row (no newline after it) is left out."""
    text, _ = whole_lines(path)
    return list(csv.DictReader(io.StringIO(text, newline="")))


def summary_value(path, prefix):
    for line in open(path):
        if line.startswith(prefix):
            return line[len(prefix):].strip()
    return None


def s12(raw):
    return raw - 4096 if raw & 0x800 else raw


def setpoint_counts(payload):
    v = int.from_bytes(payload[:6], "little")
    return [s12((v >> (12 * k)) & 0xFFF) for k in range(4)]


def first_all_zero_after(frames, t0):
    zeros = [t for t, i, d in frames if 0x201 <= i <= 0x204 and t > t0 and len(d) == 8
             and all(c == 0 for c in setpoint_counts(d))]
    return zeros[0] if zeros else None


def latched_faults(work, name):
    v = summary_value(os.path.join(work, name + ".ctrl.out"), "faults latched")
    return int(v.split()[0], 16) if v else None


def run_scenario(ctrl_out):
    """The scenario the controller ran, by the path its summary names (read from beside ctrl_out when that is
    a copy of the run's outputs, whose scenario variant was in the work dir)."""
    path = summary_value(ctrl_out, "configuration").split(" - ")[0]
    if not os.path.exists(path):
        path = os.path.join(os.path.dirname(ctrl_out), os.path.basename(path))
    return scenario(path)


class Run:
    """One run_pair run: capture, controller log and summary, bench truth and output, on one time axis."""

    def __init__(self, work, name):
        self.name = name
        self.frames = read_dump(os.path.join(work, name + ".dump"))
        self.rows = read_csv(os.path.join(work, name + ".ctrl.csv"))
        self.ctrl_out = os.path.join(work, name + ".ctrl.out")
        self.bench_out = open(os.path.join(work, name + ".bench.out")).read()
        self.truth = read_csv(os.path.join(work, name + ".truth.csv"))
        epoch = summary_value(self.ctrl_out, "loop epoch")
        m = re.match(r"(\d+) ns CLOCK_MONOTONIC, (\d+) ns CLOCK_REALTIME", epoch)
        self.mono_epoch_ns, self.rt_epoch_ns = int(m.group(1)), int(m.group(2))
        self.bench_epoch_ns = int(re.search(r"epoch (\d+) ns", self.bench_out).group(1))
        # The bench's ticks (one truth row each) on loop time.
        self.bench_ticks = [int(r["t_mono_ns"]) * 1e-9 - self.mono_epoch_ns * 1e-9 for r in self.truth]

    def bench_to_loop(self, t_bench):
        return t_bench - (self.mono_epoch_ns - self.bench_epoch_ns) * 1e-9

    def loop_to_capture(self, t_loop):
        return self.rt_epoch_ns * 1e-9 + t_loop

    def capture_to_loop(self, t_rt):
        return t_rt - self.rt_epoch_ns * 1e-9

    def first_row(self, bit):
        return next((k for k, r in enumerate(self.rows) if int(r["faults"]) & bit), None)

    def largest_gap(self, t0, t1):
        """Largest gap (loop time) between the controller's consecutive cycles, and between the bench's
        consecutive ticks, that ends in [t0, t1]: how long this host left either process unscheduled."""
        ts = [float(r["t_s"]) for r in self.rows]
        loop = max((b - a for a, b in zip(ts, ts[1:]) if t0 <= b <= t1), default=0.0)
        tb = self.bench_ticks
        bench = max((b - a - BENCH_TICK_S for a, b in zip(tb, tb[1:]) if t0 <= b <= t1), default=0.0)
        return loop, max(bench, 0.0)

    def setpoints(self):
        return [(t, d) for t, i, d in self.frames if 0x201 <= i <= 0x204 and len(d) == 8]

    def bench_freeze_before(self, t, span=0.6):
        """The longest the bench went without a tick (its truth log, one row per tick) in the span before
        loop time t, less the tick itself."""
        tb = self.bench_ticks
        return max((b - a - BENCH_TICK_S for a, b in zip(tb, tb[1:]) if t - span <= b and a <= t), default=0.0)

    def stall_explains(self, bits, t, sc):
        """Why a fault that no injection caused latched at loop time t, when this host's stall explains it: a
        bench frozen for longer than the margin of the timeout it tripped (a whole-guest freeze, after which
        the controller may run before the bench and find nothing new). None when it does not."""
        can, sup = sc["can"], sc.get("supervisor", {})
        freeze = self.bench_freeze_before(t)
        margins = []
        if bits & fault_bits.HEARTBEAT:
            # A heartbeat is at most one period old when the freeze begins.
            margins.append(can["heartbeat_period_s"] * (can.get("heartbeat_timeout_factor", 3.0) - 1.0))
        if bits & (fault_bits.POSITION_STALE | fault_bits.ESTIMATOR):
            sensor_period = 1.0 / sc["sim"]["sensor"]["rate_hz"]
            timeout = min(sup.get("position_timeout_s", 0.05), sc.get("estimator", {}).get("starvation_s", 0.05))
            margins.append(timeout - sensor_period)
        timed = fault_bits.HEARTBEAT | fault_bits.POSITION_STALE | fault_bits.ESTIMATOR
        if margins and not bits & ~timed and freeze >= min(margins):
            return (f"fault 0x{bits:x} at loop time {t:.3f} s after the bench went {freeze * 1e3:.0f} ms without a "
                    f"tick (the timeout's margin: {min(margins) * 1e3:.0f} ms)")
        return None


def gap_before_row(rows, k, default):
    """The largest gap between the logged cycles from 200 before row k up to it: a stalled host shows as a
    gap of many periods."""
    ts = [float(x["t_s"]) for x in rows[max(0, k - 200):k + 1]]
    return max((b - a for a, b in zip(ts, ts[1:])), default=default)


def explain_fault(work, name):
    """Where the first fault of the controller's log came from in time, with the largest gap between its
    cycles just before: a stalled host shows as a gap of many periods."""
    rows = read_csv(os.path.join(work, name + ".ctrl.csv"))
    for k, r in enumerate(rows):
        if r["faults"] != "0":
            gap = gap_before_row(rows, k, 0.0)
            print(f"  first fault 0x{int(r['faults']):x} at t = {r['t_s']} s (cycle {k}); largest gap between "
                  f"the 200 cycles before it: {gap * 1e3:.1f} ms")
            return


def unexpected_fault(run, bits, t, msg):
    """A fault that nothing injected: a failure, unless a freeze of this host explains it (inconclusive)."""
    why = run.stall_explains(bits, t, run_scenario(run.ctrl_out))
    if why:
        inconclusive(f"{msg}: {why}")
    else:
        fail(msg)
        explain_fault(os.path.dirname(run.ctrl_out), run.name)


def no_fault_since(run, k0, what):
    """No logged cycle from row k0 on holds a fault, or a freeze of this host explains the first that does."""
    k = next((j for j in range(k0, len(run.rows)) if run.rows[j]["faults"] != "0"), None)
    if k is None:
        ok(what)
        return
    bits, t = int(run.rows[k]["faults"]), float(run.rows[k]["t_s"])
    unexpected_fault(run, bits, t, f"fault 0x{bits:x} at {t:.3f} s ({what})")


def check_no_fault(work, name, what):
    """Nothing latched in the run (the summary), or a freeze of this host explains the first fault."""
    f = latched_faults(work, name)
    if f == 0:
        ok(f"no fault latched: {what}")
    elif f is None:
        fail("no summary from the controller")
    else:
        run = Run(work, name)
        if any(r["faults"] != "0" for r in run.rows):
            no_fault_since(run, 0, f"faults latched 0x{f:x}, {what}")
        else:
            unexpected_fault(run, f, float(run.rows[-1]["t_s"]), f"faults latched 0x{f:x} ({what})")
