"""hil.faults: corrupted and repeated frames both ways, below the E2E fault threshold: counted on both
sides, no fault, tracking as in hil.tracking.

  hil_check.py faults WORK NAME SIM_CSV
"""
import os
import re

from .e2e import e2e_ok
from .report import done, fail, ok
from .run import check_no_fault, read_dump
from .tracking import check_tracking


def counters(text, key):
    return sum(int(m) for m in re.findall(key + r" (\d+)", text))


def case_faults(work, name, sim_csv):
    bench_out = open(os.path.join(work, name + ".bench.out")).read()
    ctrl_out = os.path.join(work, name + ".ctrl.out")
    injected_rx = re.search(r"bench faults rx: frames (\d+) dropped \d+ repeated (\d+) corrupted (\d+)", bench_out)
    injected_tx = re.search(r"bench faults tx: frames (\d+) dropped \d+ repeated (\d+) corrupted (\d+)", bench_out)
    rx_rep, rx_cor = int(injected_rx.group(2)), int(injected_rx.group(3))
    tx_rep, tx_cor = int(injected_tx.group(2)), int(injected_tx.group(3))
    print(f"injected: to the nodes {rx_cor} corrupted, {rx_rep} repeated; from the nodes {tx_cor} corrupted, "
          f"{tx_rep} repeated")
    if min(rx_rep, rx_cor, tx_rep, tx_cor) == 0:
        fail("a fault kind was never injected (run too short?)")
    # Bench side: every node reads every protected frame on the bus (the one setpoint group holds both
    # coils, and the controller's heartbeat), so each injected corruption is one wrong CRC and each repeat
    # one REPEATED per node.
    node_lines = "\n".join(re.findall(r"^bench node .*$", bench_out, re.M))
    nodes = len(node_lines.splitlines())
    # A flipped bit can also make a current slot -2048, which the decoder refuses as a bad value: those
    # count as malformed.
    b_crc, b_rep = counters(node_lines, "wrong_crc"), counters(node_lines, "repeated")
    b_bad = counters(node_lines, "malformed")
    (ok if b_crc + b_bad == nodes * rx_cor else fail)(
        f"bench: {b_crc} wrong CRC + {b_bad} malformed = {nodes} nodes x {rx_cor} corrupted")
    (ok if b_rep == nodes * rx_rep else fail)(f"bench: {b_rep} repeated = {nodes} nodes x {rx_rep} repeated")
    # Controller side, against the capture: node frames (heartbeat, status, EMCY) failing their CRC and
    # identical back-to-back repeats, up to the controller's last NMT frame (its shutdown: it reads the bus
    # once more right after it). The bench runs on after the controller, so its injection totals are larger.
    frames = read_dump(os.path.join(work, name + ".dump"))
    end = max(t for t, i, _ in frames if i == 0x000)
    cap_crc = cap_rep = 0
    last = {}
    for t, i, d in frames:
        if t > end or not (0x081 <= i <= 0x0FF or 0x281 <= i <= 0x2FF or 0x701 <= i <= 0x77E):
            continue
        if not e2e_ok(i, d):
            cap_crc += 1
        elif last.get(i) == d:
            cap_rep += 1
        last[i] = d
    m = re.search(r"can e2e_rejected\s+(\d+) \(wrong crc (\d+), repeated (\d+)", open(ctrl_out).read())
    c_rej, c_crc, c_rep = int(m.group(1)), int(m.group(2)), int(m.group(3))
    print(f"controller: e2e_rejected {c_rej} (wrong crc {c_crc}, repeated {c_rep}); in the capture up to its "
          f"shutdown: {cap_crc} bad CRC, {cap_rep} repeats")
    # Lower bound: what the capture shows up to the shutdown, less one (a frame can arrive between the
    # controller's last read and its NMT frame); upper bound: what the bench injected in the whole run
    # (candump itself may miss frames on a stalled host, so the capture alone is not exact).
    (ok if cap_rep > 0 and cap_rep - 1 <= c_rep <= tx_rep else fail)(
        f"controller: {c_rep} repeated, within [{cap_rep - 1}, {tx_rep}]")
    (ok if cap_crc > 0 and cap_crc - 1 <= c_crc <= tx_cor else fail)(
        f"controller: {c_crc} wrong CRC, within [{cap_crc - 1}, {tx_cor}]")
    (ok if c_rej >= c_crc + c_rep else fail)(f"controller: e2e_rejected {c_rej} counts both")
    check_no_fault(work, name, "below the E2E fault threshold")
    check_tracking(work, name, sim_csv)
    done()
