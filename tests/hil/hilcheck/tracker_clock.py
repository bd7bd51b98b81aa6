"""hil.tracker_clock: a tracking computer with its own clock. Runs 'same' and 'tracker': the same 10 s
closed loop over the bus, first with the bench stamping on CLOCK_MONOTONIC and the controller's
[can] position_clock = "same", then with the bench's --tracker-clock OFFSET_S:DRIFT_PPM:STEP_AT_S:STEP_S
and position_clock = "estimated" (drivers/clock_sync/, docs/clock-sync.md). Judged: the bench stamped with
the clock it was asked for (its truth log's t_tracker_ns at every tick); both runs against the in-process
simulation like hil.tracking, and the tracker run's undisturbed RMS within 1.2x of the synchronized run's;
no fault in either; the controller's estimate of the tracker's clock at its newest stamp against the true
clock, within the estimator's documented error bound; its count of clock steps.

  hil_check.py tracker_clock WORK SIM_CSV OFFSET_S DRIFT_PPM STEP_AT_S STEP_S
"""
import bisect
import math
import os
import re

from .report import done, fail, inconclusive, ok
from .igtl import in_process_rms, undisturbed_rms
from .run import BENCH_TICK_S, Run, check_no_fault, run_scenario, summary_value
from .tracking import TRACKING_FACTOR, TRACKING_MIN_CYCLES

# The product's claim for a tracker on its own clock: the estimate costs at most 20 % of the synchronized
# run's RMS (the brief of the feature; the same bound hil.igtl puts on the OpenIGTLink path).
CLOCK_FACTOR = 1.2
# drivers/clock_sync/clock_offset_estimator.hpp ClockSyncOptions::step_threshold_ns: a pair more than this
# below the envelope restarts the window (a step ahead); as far above, confirmed by 8 pairs in a row, too.
STEP_THRESHOLD_S = 0.050
# What the reconstruction of each frame's one-way delay below cannot see: the kernel stamps a datagram's
# arrival (SO_TIMESTAMPNS, drivers/udp/udp_position_source.cpp) when loopback delivers it, microseconds
# after the bench's sendto; the bench sends after its tick's start (the truth row's time) by the plant's
# 1 ms of RK4; and the controller puts the kernel's CLOCK_REALTIME stamp on CLOCK_MONOTONIC through a
# realtime reading bracketed by two monotonic ones, off by up to half their span, which inside User-Mode
# Linux (each read a trapped system call) is up to a few hundred microseconds. 1 ms holds them on a
# loaded host and is still 20 times less than the step (20 ms) and 500 times less than the offset.
RECONSTRUCTION_S = 1e-3
NUMBER = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def tracker_reading_ns(epoch_ns, t_ns, offset_s, drift_ppm, step_at_s, step_s):
    """bench/tracker_clock.hpp TrackerClock::reading_ns, written again from its definition."""
    shift = offset_s * 1e9 + drift_ppm * 1e-6 * t_ns + (step_s * 1e9 if t_ns * 1e-9 >= step_at_s else 0.0)
    return epoch_ns + t_ns + int(math.floor(shift + 0.5))


def check_bench_clock(run, clock):
    """The bench printed the clock it was given, and its truth log's reading at every tick is that clock."""
    m = re.search(rf"tracker clock offset ({NUMBER}) s, drift ({NUMBER}) ppm, step ({NUMBER}) s at ({NUMBER}) s",
                  run.bench_out)
    printed = tuple(float(x) for x in m.groups()) if m else None
    want = (clock[0], clock[1], clock[3], clock[2])
    (ok if printed and all(abs(a - b) < 1e-9 for a, b in zip(printed, want)) else fail)(
        f"the bench's tracker clock: {m.group(0) if m else 'not printed'}")
    worst = max(abs(int(r["t_tracker_ns"]) - tracker_reading_ns(run.bench_epoch_ns, int(r["t_mono_ns"]) -
                                                               run.bench_epoch_ns, *clock)) for r in run.truth)
    # 1 ns: the two roundings of the same double.
    (ok if worst <= 1 else fail)(f"the truth log's t_tracker_ns is that clock at all {len(run.truth)} ticks "
                                 f"(largest difference {worst} ns)")


def frame_delays(run, sc, clock):
    """[(k, stamp_ns, image_mono_ns, delay_ns)] of every frame the bench sent, in order: the bench images
    frame k at bench time k T (its tracker's period) and sends it in the tick at or after k T + latency
    (sim_hal/sim_position_sensor.cpp, bench/emulated_bench.cpp: the newest due frame, the others dropped),
    which the kernel stamps as its arrival at the controller. delay = that tick's instant - the image's,
    both on CLOCK_MONOTONIC: the one-way delay d of docs/clock-sync.md."""
    rate, latency = sc["sim"]["sensor"]["rate_hz"], sc["sim"]["sensor"].get("latency_s", 0.0)
    period_ns = int(1e9 / rate + 0.5)
    latency_ns = int(latency * 1e9 + 0.5)
    epoch = run.bench_epoch_ns
    out, k = [], 0
    for r in run.truth:
        t = int(r["t_mono_ns"]) - epoch
        newest = None
        while k * period_ns + latency_ns <= t:
            newest = k
            k += 1
        if newest is None:
            continue
        image = epoch + newest * period_ns
        stamp = tracker_reading_ns(epoch, newest * period_ns, *clock)
        out.append((newest, stamp, image, epoch + t - image))
    return out, latency


def check_estimate(run, sc, clock):
    """The controller's estimate of the tracker's clock at its newest stamp against the truth.

    docs/clock-sync.md, Error bound: with d the one-way delay of each pair (image to arrival) and d_min the
    smallest in the window, the estimate maps a stamp to the image's local instant plus d_min, within 3.5 e,
    e being the largest over the window's first and last quarters of the smallest excess delay d - d_min
    in that quarter. So at the newest stamp
        | (estimated local - remote) - (true local - remote) - d_min | <= 3.5 e,
    with d_min and e computed here from the run's own logs (frame_delays: the bench's ticks), independently
    of the fit, and RECONSTRUCTION_S for what those logs cannot see. Of d_min the controller takes off
    [can] position_min_delay_s (the tracker's processing time, which the case configures): what remains,
    d_min - that, is latency the estimator is not told of (printed).
    A controller that ignored the offset would be 0.5 s off, one that missed the step 20 ms, one that kept
    the drift out 100 ppm x the run (1 ms at 10 s) less d's spread."""
    line = summary_value(run.ctrl_out, "position clock") or ""
    m = re.match(rf"estimated, local - remote ({NUMBER}) ns at remote ({NUMBER}) ns, drift ({NUMBER}) ppm, "
                 rf"(\d+) steps, (\d+) held out, (\d+) pairs", line)
    if not m:
        fail(f"the controller's summary has no estimate of the tracker's clock: 'position clock {line}'")
        return
    est_ns, newest_stamp, drift_ppm = int(m.group(1)), int(m.group(2)), float(m.group(3))
    steps, held_out, pairs = int(m.group(4)), int(m.group(5)), int(m.group(6))
    frames, latency = frame_delays(run, sc, clock)
    idx = min(range(len(frames)), key=lambda i: abs(frames[i][1] - newest_stamp)) if frames else None
    if idx is None or abs(frames[idx][1] - newest_stamp) > 1000:
        fail(f"no frame the bench sent has the controller's newest stamp {newest_stamp} ns")
        return
    k, stamp, image, _ = frames[idx]
    true_ns = image - stamp  # the true local - remote at that stamp: the image's instant on CLOCK_MONOTONIC
    err = (est_ns - true_ns) * 1e-9
    window = [f[3] * 1e-9 for f in frames[max(0, idx + 1 - pairs):idx + 1]]
    d_min = min(window)
    q = max(1, len(window) // 4)
    e = max(min(window[:q]) - d_min, min(window[-q:]) - d_min)
    bound = 3.5 * e + RECONSTRUCTION_S
    true_drift_ppm = -clock[1] / (1 + clock[1] * 1e-6)  # d local / d remote - 1 of a clock D ppm fast
    print(f"tracker clock: estimate at frame {k} (bench time {(image - run.bench_epoch_ns) * 1e-9:.3f} s): local - remote {est_ns * 1e-9:.9f} s, true {true_ns * 1e-9:.9f} s, error {err * 1e3:.3f} ms; "
          f"window {len(window)} pairs: d_min {d_min * 1e3:.3f} ms (latency {latency * 1e3:.1f} ms), e "
          f"{e * 1e3:.3f} ms; drift {drift_ppm:.1f} ppm (true {true_drift_ppm:.1f} ppm), {held_out} held out")
    told = sc["can"].get("position_min_delay_s", 0.0)
    hidden = d_min - told
    print(f"latency the estimate hides from the loop: d_min {d_min * 1e3:.3f} ms - position_min_delay_s "
          f"{told * 1e3:.3f} ms = {hidden * 1e3:.3f} ms (the bench's send within its {BENCH_TICK_S * 1e3:g} ms tick)")
    (ok if abs(err - d_min) <= bound else fail)(
        f"clock estimate at the newest stamp: error - d_min = {(err - d_min) * 1e3:.3f} ms, bound 3.5 e + "
        f"{RECONSTRUCTION_S * 1e3:.1f} ms = {bound * 1e3:.3f} ms")
    # The window restarts only for a step beyond the threshold; a smaller step ahead lies below the envelope
    # by less and lowers it within one frame, a smaller step back stays in the fit until the window has
    # turned over (docs/clock-sync.md, Steps).
    expected = 1 if abs(clock[3]) > STEP_THRESHOLD_S else 0
    (ok if steps == expected else fail)(
        f"clock steps counted: {steps}, expected {expected} (a {clock[3] * 1e3:g} ms step against the "
        f"{STEP_THRESHOLD_S * 1e3:g} ms threshold)")
    after = re.search(r"(\d+) frames stamped after the step", run.bench_out)
    (ok if after and int(after.group(1)) > 0 and image - run.bench_epoch_ns >= clock[2] * 1e9 else fail)(
        f"the step came during the run: {after.group(1) if after else '?'} frames stamped after it, the newest "
        f"the controller took at bench time {(image - run.bench_epoch_ns) * 1e-9:.3f} s")


def case_tracker_clock(work, sim_csv, offset_s, drift_ppm, step_at_s, step_s):
    clock = (float(offset_s), float(drift_ppm), float(step_at_s), float(step_s))
    same = Run(work, "same")
    e_ref = in_process_rms(sim_csv, same.ctrl_out)
    e_same, n_same, _ = undisturbed_rms(work, "same", e_ref)
    e_trk, n_trk, trk = undisturbed_rms(work, "tracker", e_ref)
    if e_same is None or e_trk is None:
        fail(f"a run never tracked (synchronized: {e_same is not None}, tracker clock: {e_trk is not None})")
    elif min(n_same, n_trk) < TRACKING_MIN_CYCLES:
        inconclusive(f"undisturbed cycles: synchronized {n_same}, tracker clock {n_trk} (need {TRACKING_MIN_CYCLES})")
    else:
        print(f"true RMS over the bus, undisturbed cycles: synchronized clocks {e_same * 1e6:.2f} um ({n_same}), "
              f"tracker clock {e_trk * 1e6:.2f} um ({n_trk}), in process {e_ref * 1e6:.2f} um; ratio "
              f"{e_trk / e_same:.3f}")
        (ok if e_trk <= TRACKING_FACTOR * e_ref else fail)(
            f"tracker-clock accuracy within {TRACKING_FACTOR}x of the in-process simulation")
        (ok if e_trk <= CLOCK_FACTOR * e_same else fail)(
            f"tracker-clock RMS {e_trk * 1e6:.2f} um within {CLOCK_FACTOR}x of the synchronized run's "
            f"{e_same * 1e6:.2f} um")
    same_clock = summary_value(same.ctrl_out, "position clock")
    (ok if same_clock == "same" else fail)(f"synchronized run: position clock {same_clock}")
    (ok if "tracker clock" not in same.bench_out and
     all(r["t_tracker_ns"] == r["t_mono_ns"] for r in same.truth) else fail)(
        "synchronized run: the bench stamped on CLOCK_MONOTONIC")
    check_bench_clock(trk, clock)
    check_estimate(trk, run_scenario(trk.ctrl_out), clock)
    check_no_fault(work, "same", "synchronized clocks")
    check_no_fault(work, "tracker", "tracker clock estimated")
    done()
