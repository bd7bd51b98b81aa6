"""hil.igtl: the tracker on OpenIGTLink over the bus. Runs 'udp' and 'igtl': the same 10 s scenario with
the bench's tracker sending datagrams, then publishing OpenIGTLink TRANSFORM (the bench a client, the
controller a server on 18944, Slicer-style); each judged against the in-process simulation like
hil.tracking, and the OpenIGTLink run's undisturbed RMS within 1.2x of the datagram run's. Then the
tracker restarted mid-run, at bench time RESTART_AT_S (its sockets closed for a while, then reconnecting),
once the controller tracks (a restart before that is not judged): run 'stale' with the HIL
file's 0.25 s position timeout and a 1.0 s restart latches the stale-position fault (or the estimator's
starvation, 0.25 s too) after the last frame; run 'recover' with both limits at 1 s and a 0.3 s restart
latches nothing and tracks after the reconnection.

  hil_check.py igtl WORK SIM_CSV RESTART_AT_S STALE_FOR_S RECOVER_FOR_S
"""
import os
import re

from . import fault_bits
from .report import done, fail, inconclusive, ok
from .run import (TRACKING, Run, check_no_fault, gap_before_row, latched_faults, read_csv, run_scenario,
                  summary_value)
from .tracking import (TRACKING_FACTOR, TRACKING_MIN_CYCLES, bus_errors, first_tracking, rms, stall_windows,
                       tracking_physics)

# The OpenIGTLink run against the datagram run: both carry the same tracker frames (rate, latency, noise
# and its seed), OpenIGTLink in float32 millimetres (3e-9 m at 50 mm, far below the 10 um noise); what
# separates the two RMS figures is the host's scheduling. 1.2 is the bound the product claims.
IGTL_FACTOR = 1.2
HOLD, SHUTDOWN = "4", "6"  # SupervisorState::kHold, kShutdown in the CSV's state column


def in_process_rms(sim_csv, ctrl_out):
    """The in-process simulation's RMS tracking error, over its tracking cycles from 4 / sigma after it armed
    (sigma: the slowest closed-loop pole the controller's summary ctrl_out names): the reference both
    transports are judged against."""
    sim = read_csv(sim_csv)
    _, _, sigma, _ = tracking_physics(ctrl_out)
    sim_arm = first_tracking(sim)
    return rms([float(r["yd0_m"]) - float(r["y0_m"]) for r in sim
                if r["state"] == TRACKING and float(r["t_s"]) > sim_arm + 4.0 / sigma])


def undisturbed_rms(work, name, e_ref):
    run = Run(work, name)
    v_max, a_f, sigma, period = tracking_physics(run.ctrl_out)
    arm = first_tracking(run.rows)
    if arm is None:
        return None, 0, run
    windows, _ = stall_windows(run, v_max, a_f, sigma, period, e_ref)
    windows.append((arm, arm + 4.0 / sigma))
    err = bus_errors(run, lambda t: any(a <= t <= b for a, b in windows))
    return rms(err), len(err), run


def igtl_summary(work, name):
    """(received, rejected, connections) from the controller's exit summary."""
    out = os.path.join(work, name + ".ctrl.out")
    pos = summary_value(out, "position") or ""
    link = summary_value(out, "openigtlink link") or ""
    m = re.search(r"openigtlink \w+ \w+, (\d+) received, (\d+) non-finite, (\d+) rejected", "position " + pos)
    c = re.search(r"(\d+) connections", link)
    if not m or not c:
        return None
    return int(m.group(1)), int(m.group(3)), int(c.group(1))


def bench_epoch_ns(work, name):
    return int(re.search(r"epoch (\d+) ns", open(os.path.join(work, name + ".bench.out")).read()).group(1))


def case_igtl(work, sim_csv, restart_at, stale_for, recover_for):
    restart_at, stale_for, recover_for = float(restart_at), float(stale_for), float(recover_for)
    # Accuracy: both runs against the simulation, then against each other.
    run = Run(work, "udp")
    e_ref = in_process_rms(sim_csv, run.ctrl_out)
    e_udp, n_udp, _ = undisturbed_rms(work, "udp", e_ref)
    e_igtl, n_igtl, _ = undisturbed_rms(work, "igtl", e_ref)
    if e_udp is None or e_igtl is None:
        fail(f"a run never tracked (datagram: {e_udp is not None}, OpenIGTLink: {e_igtl is not None})")
    elif min(n_udp, n_igtl) < TRACKING_MIN_CYCLES:
        inconclusive(f"undisturbed cycles: datagram {n_udp}, OpenIGTLink {n_igtl} (need {TRACKING_MIN_CYCLES})")
    else:
        print(f"true RMS over the bus, undisturbed cycles: datagram {e_udp * 1e6:.2f} um ({n_udp}), OpenIGTLink "
              f"{e_igtl * 1e6:.2f} um ({n_igtl}), in process {e_ref * 1e6:.2f} um; OpenIGTLink / datagram "
              f"{e_igtl / e_udp:.2f}")
        (ok if e_igtl <= TRACKING_FACTOR * e_ref else fail)(
            f"OpenIGTLink accuracy within {TRACKING_FACTOR}x of the in-process simulation")
        (ok if e_igtl <= IGTL_FACTOR * e_udp else fail)(
            f"OpenIGTLink RMS {e_igtl * 1e6:.2f} um within {IGTL_FACTOR}x of the datagram path's {e_udp * 1e6:.2f} um")
    s = igtl_summary(work, "igtl")
    if s is None:
        fail("the OpenIGTLink run's summary has no openigtlink lines")
    else:
        received, rejected, conns = s
        (ok if received > 0 and rejected == 0 and conns >= 1 else fail)(
            f"OpenIGTLink stream: {received} received, {rejected} rejected, {conns} connection(s)")
    check_no_fault(work, "udp", "datagram run")
    check_no_fault(work, "igtl", "OpenIGTLink run")

    # The restart that outlasts the limits: a stale-position (or starvation) fault, and only that, no
    # earlier than the restart and within the timeout + 2 periods + the largest cycle gap after it.
    stale_bits = fault_bits.POSITION_STALE | fault_bits.ESTIMATOR
    f = latched_faults(work, "stale")
    (ok if f is not None and f & stale_bits and not f & ~stale_bits else fail)(
        f"tracker restarted for {stale_for} s: faults latched 0x{f if f is not None else -1:x} "
        f"(expected position stale and/or estimator starved only)")
    rows = read_csv(os.path.join(work, "stale.ctrl.csv"))
    sc = run_scenario(os.path.join(work, "stale.ctrl.out"))
    ctrl_epoch = int(summary_value(os.path.join(work, "stale.ctrl.out"), "loop epoch").split()[0])
    t_stop = restart_at - (ctrl_epoch - bench_epoch_ns(work, "stale")) * 1e-9
    # Whichever limit is shorter latches first: the supervisor's stale timeout or the estimator's starvation.
    timeout = min(sc["supervisor"]["position_timeout_s"], sc["estimator"]["starvation_s"])
    period = 1.0 / sc["loop"]["rate_hz"]
    first = next((k for k, r in enumerate(rows) if int(r["faults"]) & stale_bits), None)
    armed = first_tracking(rows)
    if armed is None or armed > t_stop:
        inconclusive(f"stale: the controller tracked first at {armed} s, after the tracker's restart at loop time "
                     f"{t_stop:.3f} s (a slow start on a loaded host)")
    elif first is None:
        fail("tracker restart: no stale-position fault in the log")
    else:
        t_fault = float(rows[first]["t_s"])
        bound = timeout + 2 * period + gap_before_row(rows, first, period)
        (ok if t_stop <= t_fault <= t_stop + bound else fail)(
            f"tracker stopped at loop time {t_stop:.3f} s, fault {(t_fault - t_stop) * 1e3:.1f} ms later "
            f"(bound {bound * 1e3:.1f} ms)")
    s = igtl_summary(work, "stale")
    (ok if s and s[2] >= 2 else fail)(f"the restarted tracker connected again: {s[2] if s else '?'} connections")

    # The restart within the limits: no fault, two connections, tracking after the reconnection.
    check_no_fault(work, "recover", f"tracker restarted for {recover_for} s within the 1 s limits")
    s = igtl_summary(work, "recover")
    (ok if s and s[2] >= 2 else fail)(f"recover: {s[2] if s else '?'} connections")
    rows = read_csv(os.path.join(work, "recover.ctrl.csv"))
    ctrl_epoch = int(summary_value(os.path.join(work, "recover.ctrl.out"), "loop epoch").split()[0])
    t_back = restart_at + recover_for - (ctrl_epoch - bench_epoch_ns(work, "recover")) * 1e-9
    # Every cycle from 0.5 s after the tracker came back to the run's end (its shutdown cycle aside) in
    # closed loop: the reconnected stream carried it on.
    armed = first_tracking(rows)
    t_restart = t_back - recover_for
    if armed is None or armed > t_restart:
        inconclusive(f"recover: the controller tracked first at {armed} s, after the tracker's restart at loop "
                     f"time {t_restart:.3f} s (a slow start on a loaded host)")
    after = [r for r in rows if float(r["t_s"]) > t_back + 0.5 and r["state"] != SHUTDOWN]
    (ok if after and all(r["state"] in (TRACKING, HOLD) for r in after) else fail)(
        f"recover: closed loop in all {len(after)} cycles from 0.5 s after the tracker came back")
    done()
