"""hil.flood: a babbling node holds the bus (ema-bench-sim --babble: 8-byte frames on 0x001 at the bus's
pace, with the bench's nodes receiving as a bus of the configured bit rate would deliver: the controller's
frames in its order, behind the babbler) while the operator tracks; then the operator resets and arms again (hil_states_check.py flood).

The load is computed here again from the capture, with this file's own frame lengths (ISO 11898-1 classic
frame with a standard identifier, no stuff bits: 19 header + 8 per data byte + 16 CRC and delimiter + 12 ACK,
EOF and intermission bits), over the controller's window (docs/can-protocol.md, Measured load): the moment
it reaches the limit is when the controller must latch "flood", not before."""
import bisect
import math
import re

from . import fault_bits
from .operator_run import DEADMAN_DOWN, DEADMAN_UP, FAULT, IDLE, RESET_DOWN, SHUTDOWN, SLACK, TRACKING, WAITING
from .report import done, fail, inconclusive, ok
from .run import BENCH_STALL_S, BENCH_TICK_S
from .states import check_controller_heartbeat, check_logs, check_reset_restarts, check_shutdown

WINDOW_S = 0.020              # the controller's window (drivers/can/bus_load_monitor.hpp kBusLoadWindowNs)
BABBLE_ID = 0x001
BABBLE_MARK = bytes([0xBA, 0xBB, 0x1E, 0x00])  # the bench's babbler's first payload bytes
POLL_BUDGET = 256             # frames the controller's monitor reads a poll (can_coil_bus.cpp)
FLOOD_NAME = "flood"


def frame_bits(data):
    """Classic frame with a standard identifier, no stuff bits."""
    return 19 + 8 * len(data) + 16 + 12


def first_crossing(cap, bitrate, limit):
    """(time, load) of the first frame at whose stamp the frames stamped within the window before it take
    `limit` of the bus, or None; the window ends at the newest frame, as the controller's does."""
    times = [tt for tt, _, _ in cap]
    bits = [frame_bits(d) for _, _, d in cap]
    acc, lo = 0, 0
    for k, t in enumerate(times):
        acc += bits[k]
        while times[lo] < t - WINDOW_S:
            acc -= bits[lo]
            lo += 1
        load = acc / (bitrate * WINDOW_S)
        if load >= limit:
            return t, load, k - lo + 1
    return None


def check_flood(r, babble_at_s, babble_for_s):
    check_logs(r)
    check_controller_heartbeat(r)
    sc = r.sc
    flood_bit = fault_bits.BITS.get(FLOOD_NAME)
    if flood_bit is None:
        fail(f"no fault bit named {FLOOD_NAME!r} in {fault_bits.PATH}")
        done()
    limit = sc["can"].get("bus_load_limit", 0.9)
    bitrate = sc["can"]["bitrate_bps"]
    if any(len(d) > 8 for _, _, d in r.cap):
        fail("a CAN FD frame in the capture: this judge counts classic frames only")
        done()
    (t_press1, t_press2), (t_release,) = r.step_times(DEADMAN_DOWN), r.step_times(DEADMAN_UP)
    (t_reset,) = r.step_times(RESET_DOWN)
    babble = [tt for tt, i, d in r.cap if i == BABBLE_ID and bytes(d[:4]) == BABBLE_MARK]
    t_b0, t_b1 = r.bench_to_loop(babble_at_s), r.bench_to_loop(babble_at_s + babble_for_s)
    print(f"operator on loop time: deadman {t_press1:.3f} s, babble {t_b0:.3f}-{t_b1:.3f} s, release "
          f"{t_release:.3f} s, reset {t_reset:.3f} s, deadman {t_press2:.3f} s, SIGINT {r.sigint_before:.3f} s")
    if not babble:
        fail("no frame of the babbling node in the capture")
        done()
    # At the bus's pace the babbler sends one 111-bit frame every 111 us: (D / 111 us) frames, fewer when
    # the bench stalls (it catches up with what the bus would have carried, in a burst).
    expected = babble_for_s * bitrate / frame_bits(bytes(8))
    (ok if 0.5 * expected <= len(babble) <= expected + 1 else fail)(
        f"babble: {len(babble)} frames on 0x{BABBLE_ID:03x} captured {babble[0]:.3f}-{babble[-1]:.3f} s, at "
        f"most {expected:.0f} for {babble_for_s} s at the bus's pace (at least half)")
    r.check_sequence_is([IDLE, TRACKING, FAULT, WAITING, IDLE, TRACKING, SHUTDOWN])
    k_track = r.transition("deadman pressed", t_press1, TRACKING)
    if k_track is None or r.t[k_track] > babble[0]:
        inconclusive("the controller was not tracking when the babble started")
        done()

    # Detection: the first cycle after the capture's window load reaches the limit, later only by the
    # polls a backlog of frames needs (POLL_BUDGET a poll); never before.
    crossing = first_crossing(r.cap, bitrate, limit)
    if crossing is None:
        inconclusive(f"the capture's load never reached the limit {limit} (the bench stalled throughout?)")
        done()
    t_cross, load, in_window = crossing
    k_flood = next((k for k in range(len(r.rows)) if r.faults[k] & flood_bit), None)
    if k_flood is None:
        fail(f"no {FLOOD_NAME!r} fault though the capture's load reached {load:.2f} at {t_cross:.3f} s")
        done()
    j = bisect.bisect_left(r.t, t_cross)
    polls = 1 + in_window // POLL_BUDGET
    t_last = r.t[min(j + polls, len(r.t) - 1)] if j < len(r.t) else math.inf
    (ok if t_cross - SLACK <= r.t[k_flood] <= t_last + SLACK else fail)(
        f"flood latched at {r.t[k_flood]:.4f} s: the capture's 20 ms load reached {load:.3f} (limit {limit}) at "
        f"{t_cross:.4f} s, {(t_cross - babble[0]) * 1e3:.1f} ms after the first babble frame; bound: the "
        f"{polls} cycle(s) from then ({t_last:.4f} s) that drain its {in_window} frames")
    others = r.faults[k_flood] & ~flood_bit
    (ok if others == 0 else fail)(
        f"flood alone in the detecting cycle (faults 0x{r.faults[k_flood]:x})")
    # Zero current from the fault to the re-arm, in the log at once (what reaches the drivers is theirs).
    k_rearm = r.first(lambda k: r.state[k] == TRACKING, t_press2)
    end = r.t[k_rearm] if k_rearm is not None else r.t[-1]
    nonzero = [k for k in range(k_flood, len(r.rows)) if r.t[k] < end and any(x != 0.0 for x in r.current[k])]
    (ok if not nonzero else fail)(f"log: zero current in every cycle from the fault to the re-arm ({len(nonzero)} not)")

    # The coils: energized before the babble, de-energized within the drivers' watchdog after it started
    # (the last SYNC the nodes received came before it): watchdog_cycles loop periods, one bench tick to
    # act, 5 L/R for the current to fall below 1 % of its value, plus the bench's own stalls, which it
    # forgives its watchdogs (every tick more than kStallNs late shifts them by its lateness:
    # bench/emulated_bench.cpp forgive_own_stall), and its largest tick gap.
    # The controller's zero setpoints and NMT stop wait in its queue behind a setpoint the babbler beats.
    truth = [(tb, row) for tb, row in zip(r.bench_ticks, r.truth)]
    coils = [k for k in r.truth[0] if re.fullmatch(r"i\d+_a", k)] if r.truth else []
    before = [max(abs(float(row[c])) for c in coils) for tb, row in truth if t_b0 - 0.5 <= tb < t_b0]
    if not coils or not before or max(before) < 0.05:
        inconclusive("no coil current before the babble to see fall")
    else:
        i0 = max(before)
        tau = max(L / R for L, R in zip(sc["bench"]["coil_inductance_h"], sc["bench"]["coil_resistance_ohm"]))
        wd = sc["can"]["watchdog_cycles"] * r.period
        off = next((tb for tb, row in truth if tb >= t_b0 and all(abs(float(row[c])) <= 0.01 * i0 for c in coils)),
                   None)
        t_end = off if off is not None else t_b1
        _, bench_gap = r.largest_gap(t_b0, t_end)
        tb = r.bench_ticks
        forgiven = sum(b - a - BENCH_TICK_S for a, b in zip(tb, tb[1:])
                       if t_b0 <= b <= t_end and b - a - BENCH_TICK_S > BENCH_STALL_S)
        bound = wd + BENCH_TICK_S + 5 * tau + forgiven + bench_gap
        (ok if off is not None and off - t_b0 <= bound else fail)(
            f"coils below 1 % of {i0:.2f} A {((off or math.inf) - t_b0) * 1e3:.1f} ms after the babble started "
            f"(bound {bound * 1e3:.1f} ms: watchdog {wd * 1e3:.0f} ms + a tick + 5 L/R + the bench's forgiven "
            f"stalls {forgiven * 1e3:.1f} ms + its largest gap {bench_gap * 1e3:.1f} ms)")
    m = re.search(r"^can bus load\s+peak ([\d.]+) %", r.out, re.M)
    (ok if m and float(m.group(1)) >= 100 * limit else fail)(
        f"summary: bus load peak {m.group(1) if m else '?'} % (limit {100 * limit:.0f} %)")
    # The fault stays until the operator's reset, after the babble; then the drivers restart and it arms.
    held = [r.state[k] for k in range(k_flood, len(r.rows)) if r.t[k] < t_reset - SLACK]
    (ok if held and all(s == FAULT for s in held) else fail)(
        f"latched to the reset: {len(held)} cycles, states {sorted(set(held))}")
    (ok if t_reset > babble[-1] + WINDOW_S else fail)(
        f"the reset at {t_reset:.3f} s comes after the babble's last frame at {babble[-1]:.3f} s")
    check_reset_restarts(r, t_reset, t_press2)
    check_shutdown(r)
    done()
