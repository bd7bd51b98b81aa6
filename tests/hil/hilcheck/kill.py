"""hil.kill: the controller SIGKILLed; every node's watchdog stops its coil (EMCY 0xFF02, then a status
with 0 A and "de-energized") within the watchdog and what the bench's own stalls cost.

  hil_check.py kill WORK NAME SCENARIO
"""
import math
import os
import re

from .report import done, fail, ok
from .run import BENCH_STALL_S, BENCH_TICK_S, explain_fault, read_csv, read_dump, scenario


def case_kill(work, name, scenario_path):
    sc = scenario(scenario_path)
    can, rate = sc["can"], sc["loop"]["rate_hz"]
    period = 1.0 / rate
    watchdog = can["watchdog_cycles"] * period
    status_period = can["status_period_s"]
    frames = read_dump(os.path.join(work, name + ".dump"))
    syncs = [t for t, i, _ in frames if i == 0x080]
    if not syncs:
        fail("no SYNC captured")
        done()
    last_sync = syncs[-1]
    # Coil current decays with tau = L/R from at most the current limit to below half a count.
    bench = sc["can"].get("bench", {})
    tau = max(l / r for l, r in zip(bench.get("coil_inductance_h", [1e-3]), bench.get("coil_resistance_ohm", [1.0])))
    limit = max(sc["coils"]["current_limit_a"])
    scale = can.get("current_scale_a_per_count", 0.01)
    decay = tau * math.log(limit / (0.5 * scale))
    # The bench forgives its own stalls to the watchdog (its firmware would not have stalled), so each
    # stall of the bench after the last SYNC delays the expiry by its length, and one that held the last
    # SYNC in the queue delays its application by at most its length. The stalls are the gaps between the
    # bench's ticks in its truth log (one row per tick), put on the capture's clock by the bench's two
    # epochs. On top: the tick that read the last SYNC, the expiring tick and the send after it may each be
    # up to BENCH_STALL_S late without counting as a stall, and the watchdog is checked once a tick.
    bench_out = open(os.path.join(work, name + ".bench.out")).read()
    m = re.search(r"epoch (\d+) ns CLOCK_MONOTONIC, (\d+) ns CLOCK_REALTIME", bench_out)
    mono_to_rt = (int(m.group(2)) - int(m.group(1))) * 1e-9
    ticks = [int(r["t_mono_ns"]) * 1e-9 + mono_to_rt for r in read_csv(os.path.join(work, name + ".truth.csv"))]
    stalls = [(a, b) for a, b in zip(ticks, ticks[1:]) if b - a - BENCH_TICK_S > BENCH_STALL_S]
    # Stalls up to the latest instant the EMCY may come (a fixed point: each stall found moves it on).
    unforgiven = 3 * BENCH_STALL_S + BENCH_TICK_S
    horizon = last_sync + watchdog + unforgiven
    while True:
        stalled = sum(b - a for a, b in stalls if a < horizon + decay + status_period and b > last_sync)
        grown = last_sync + watchdog + stalled + unforgiven
        if grown <= horizon:
            break
        horizon = grown
    allowance = stalled + unforgiven
    emcy_bound = watchdog + allowance
    status_bound = watchdog + decay + status_period + allowance
    # Precondition: the drivers were operational (heartbeat state 0x05) when the controller died; a
    # controller already in its safe state has stopped them (NMT stop), and no watchdog is involved.
    for node in can["node_ids"]:
        states = [d[0] for t, i, d in frames if i == 0x700 + node and t <= last_sync and len(d) == 5]
        if not states or states[-1] != 0x05:
            fail(f"node {node} was not operational before the kill (state {states[-1] if states else None})")
            explain_fault(work, name)
    print(f"last SYNC at {last_sync:.6f}; watchdog {watchdog * 1e3:.1f} ms, status period {status_period * 1e3:.0f} "
          f"ms, decay to < 0.5 count {decay * 1e3:.1f} ms, scheduling allowance {allowance * 1e3:.1f} ms (the "
          f"bench's stalls from the last SYNC on, {stalled * 1e3:.1f} ms, + 3 x {BENCH_STALL_S * 1e3:.0f} ms of "
          f"unforgiven lateness + a tick)")
    for node in can["node_ids"]:
        emcy = [(t, d) for t, i, d in frames if i == 0x080 + node and t > last_sync and len(d) == 8
                and int.from_bytes(d[0:2], "little") == 0xFF02]
        zero = [(t, d) for t, i, d in frames if i == 0x280 + node and t > last_sync and len(d) == 8
                and abs(int.from_bytes(d[0:2], "little", signed=True)) == 0
                and int.from_bytes(d[3:5], "little") & (1 << 8)]
        if not emcy:
            fail(f"node {node}: no watchdog EMCY (0xFF02) after the last SYNC")
        else:
            dt = emcy[0][0] - last_sync
            (ok if dt <= emcy_bound else fail)(
                f"node {node}: watchdog EMCY {dt * 1e3:.1f} ms after the last SYNC (bound {emcy_bound * 1e3:.1f} ms)")
        if not zero:
            fail(f"node {node}: no status with zero current and 'de-energized' after the last SYNC")
        else:
            dt = zero[0][0] - last_sync
            (ok if dt <= status_bound else fail)(
                f"node {node}: status shows 0 A, de-energized, {dt * 1e3:.1f} ms after the last SYNC "
                f"(bound {status_bound * 1e3:.1f} ms)")
    exp = len(re.findall(r"latched 1", bench_out))
    (ok if exp == len(can["node_ids"]) else fail)(f"{exp} of {len(can['node_ids'])} nodes latched at bench exit")
    done()
