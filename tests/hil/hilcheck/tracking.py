"""hil.tracking: the true tracking error over the bus against the in-process simulation of the same
scenario, over the cycles that a stalled host left undisturbed; no fault.

  hil_check.py tracking WORK NAME SIM_CSV
"""
import bisect
import math
import os
import re
import sys

from .report import done, fail, inconclusive, ok
from .run import BENCH_TICK_S, TRACKING, Run, check_no_fault, read_csv, run_scenario, summary_value


# The tracking comparison: the true error over the bus against the in-process simulation of the same
# scenario, over the cycles that a stalled host left undisturbed.
#
# Inside User-Mode Linux (one virtual CPU for the controller, the bench and candump) on a shared host,
# either process is at times left unscheduled for tens to hundreds of milliseconds. While the loop is
# stalled its current is held and the reference, which advances once per executed cycle, stands still;
# the robot (drag time constant 1/|a1| = 6.5 ms) follows the blood and the held gradient. Over a gap g
# (beyond the one period or bench tick that is no stall) the error grows by at most
#     E(g) = v_max g + 1/2 a_f g^2
# with v_max the reference's speed limit and a_f the largest flow acceleration (eq. 29, v_f = v0 (1 +
# 1.15 sin 2 pi t): |dv_f/dt| <= 1.15 2 pi v0). The closed loop removes it no slower than its slowest pole
# sigma, so it is below the in-process RMS e_ref after ln(E / e_ref) / sigma. Those cycles measure the host,
# not the product, and are left out; so is each run's start transient, 4 / sigma after arming in both runs
# (the bench starts before the controller, so at acquisition the robot already moves with the blood, where
# in process it starts at rest).
#
# What remains differs from the simulation by the setpoints reaching the coils one SYNC later plus the
# coils' L/R = 1 ms, against instant currents in process: measured ratios 1.1-1.6 on the 2-core machine.
# The bound 3 catches what a regression does (a wrong sign, a wrong scale, a lost axis or a broken
# estimator give errors of millimetres, 100x) without reading scheduling noise as one.
TRACKING_FACTOR = 3.0
# With fewer undisturbed cycles than this the host was too loaded to judge: 0.5 s at the HIL scenario's
# 200 Hz, over three time constants of the slowest pole (1/sigma = 142 ms), so that the RMS covers the
# closed loop's own response and not one moment of it.
TRACKING_MIN_CYCLES = 100
EQ29_ACCEL_PER_MEAN = 1.15 * 2 * math.pi   # [1/s] largest |dv_f/dt| of eq. 29 per unit of its mean v0
NUMBER = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def tracking_physics(ctrl_out):
    """(v_max, a_f, sigma, period): the reference's speed limit and the slowest closed-loop pole as the
    controller printed them, the flow acceleration and loop period of the scenario it names (read from
    beside ctrl_out when that is a copy of the run's outputs, whose scenario variant was in the work dir)."""
    v_max = float(re.match(NUMBER, summary_value(ctrl_out, "reference limits")).group(0))
    # "-16.478+17.214i 1/s, -16.478-17.214i 1/s, -7.044+0i 1/s"
    poles = re.findall(rf"({NUMBER})[-+]\d+(?:\.\d+)?(?:e[-+]?\d+)?i", summary_value(ctrl_out, "closed-loop poles"))
    sigma = min(-float(re_part) for re_part in poles)
    sc = run_scenario(ctrl_out)
    flow = sc["sim"]["flow"]
    if flow.get("profile") != "eq29":
        sys.exit(f"hil_check: the tracking bound is derived for the eq. 29 flow, not {flow.get('profile')!r}")
    return v_max, EQ29_ACCEL_PER_MEAN * flow["mean_mps"], sigma, 1.0 / sc["loop"]["rate_hz"]


def stall_windows(run, v_max, a_f, sigma, period, e_ref):
    """Loop-time intervals [start of the gap, end of its recovery] of every gap of either process whose
    error E(g) exceeds e_ref, with the largest gap and the count."""
    ts = [float(r["t_s"]) for r in run.rows]
    windows, largest = [], 0.0
    for times, step in ((ts, period), (run.bench_ticks, BENCH_TICK_S)):
        for a, b in zip(times, times[1:]):
            g = b - a - step
            largest = max(largest, g)
            e = v_max * g + 0.5 * a_f * g * g
            if g > 0 and e > e_ref:
                windows.append((a, b + math.log(e / e_ref) / sigma))
    return windows, largest


def bus_errors(run, skip):
    """y_d (controller log) - true y (bench truth, interpolated to the cycle's time) for each tracking
    cycle for which skip(t) is false."""
    tt = [int(r["t_mono_ns"]) for r in run.truth]
    ty = [float(r["y0_m"]) for r in run.truth]
    err = []
    for r in run.rows:
        t = float(r["t_s"])
        if r["state"] != TRACKING or skip(t):
            continue
        ta = run.mono_epoch_ns + t * 1e9
        i = bisect.bisect_left(tt, ta)
        if 0 < i < len(tt):
            y = ty[i - 1] + (ty[i] - ty[i - 1]) * (ta - tt[i - 1]) / (tt[i] - tt[i - 1])
            err.append(float(r["yd0_m"]) - y)
    return err


def rms(err):
    return math.sqrt(sum(e * e for e in err) / len(err)) if err else float("inf")


def first_tracking(rows):
    return next((float(r["t_s"]) for r in rows if r["state"] == TRACKING), None)


def check_tracking(work, name, sim_csv):
    run = Run(work, name)
    v_max, a_f, sigma, period = tracking_physics(run.ctrl_out)
    settle = 4.0 / sigma
    sim = read_csv(sim_csv)
    sim_arm, bus_arm = first_tracking(sim), first_tracking(run.rows)
    if bus_arm is None:
        fail("the controller never tracked over the bus")
        return
    ref_err = [float(r["yd0_m"]) - float(r["y0_m"]) for r in sim
               if r["state"] == TRACKING and float(r["t_s"]) > sim_arm + settle]
    e_ref = rms(ref_err)
    windows, largest = stall_windows(run, v_max, a_f, sigma, period, e_ref)
    windows.append((bus_arm, bus_arm + settle))
    err = bus_errors(run, lambda t: any(a <= t <= b for a, b in windows))
    everything = bus_errors(run, lambda t: False)
    e_bus = rms(err)
    print(f"bounds from the run: v_max {v_max * 1e3:.3g} mm/s, flow acceleration {a_f * 1e3:.3g} mm/s^2, "
          f"slowest pole {sigma:.3g} 1/s (start transient {settle * 1e3:.0f} ms)")
    print(f"stalls: {len(windows) - 1} gap(s) of either process with E(g) > {e_ref * 1e6:.1f} um, largest gap "
          f"{largest * 1e3:.1f} ms; all tracking cycles: RMS {rms(everything) * 1e6:.2f} um ({len(everything)})")
    print(f"true RMS tracking error over the bus {e_bus * 1e6:.2f} um ({len(err)} undisturbed cycles), in "
          f"process {e_ref * 1e6:.2f} um ({len(ref_err)} cycles), ratio {e_bus / e_ref:.2f}, bound {TRACKING_FACTOR}")
    if len(err) < TRACKING_MIN_CYCLES:
        inconclusive(f"only {len(err)} undisturbed tracking cycles over the bus (need {TRACKING_MIN_CYCLES}): the "
                     f"host stalled the run {len(windows) - 1} times, at most {largest * 1e3:.0f} ms")
    elif e_bus <= TRACKING_FACTOR * e_ref:
        ok(f"bus accuracy within {TRACKING_FACTOR}x of the in-process simulation")
    else:
        fail(f"bus RMS {e_bus * 1e6:.2f} um > {TRACKING_FACTOR} x {e_ref * 1e6:.2f} um")



def check_authenticated_stream(work, name):
    """The run's position stream was keyed (hil_test.sh gives both ends the key): the controller's summary
    line 'position auth keyed, N bad MAC, N unauthenticated, N not allowed, N too old, ...' shows no datagram
    refused for its authentication or age, and its 'position' line that datagrams were received. The bench
    is the only sender on the port, so every rejection would be a fault of the signing or the checking."""
    out = os.path.join(work, f"{name}.ctrl.out")
    auth = summary_value(out, "position auth") or ""
    m = re.match(r"(keyed|no key), (\d+) bad MAC, (\d+) unauthenticated, (\d+) not allowed, (\d+) too old", auth)
    pos = re.match(r"(\d+) received, \d+ malformed", summary_value(out, "position  ") or "")
    if not m or not pos:
        fail(f"the controller's summary has no 'position auth' or 'position' line: {auth!r}")
        return
    keyed, bad_mac, unauth, not_allowed, too_old = m.group(1), *map(int, m.groups()[1:])
    received = int(pos.group(1))
    (ok if keyed == "keyed" and bad_mac == unauth == not_allowed == too_old == 0 and received > 0 else fail)(
        f"authenticated stream: {keyed}, {received} received, {bad_mac} bad MAC, {unauth} unauthenticated, "
        f"{not_allowed} not allowed, {too_old} too old")


def case_tracking(work, name, sim_csv):
    check_authenticated_stream(work, name)
    check_tracking(work, name, sim_csv)
    check_no_fault(work, name, "tracking only")
    done()
