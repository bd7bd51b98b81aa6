#!/usr/bin/python3
"""drivers.dbc_for_nodes: gen_dbc.py --node-ids writes a DBC for a bench whose node IDs are not 1..16
(here 3, 100 and 127 with the controller at 0x7E): canmatrix finds each node's heartbeat, status and EMCY at
0x700/0x280/0x080 + its ID (docs/can-protocol.md, identifiers), no other node's, the controller's heartbeat,
and refuses IDs outside 1..127, repeated, or shared with the controller, naming them. With --config (argument 1:
the ema-controller that reads it) the DBC is the one of the configuration's [can] settings, and a configuration
the controller refuses is refused with its message."""
import os
import subprocess
import sys
import tempfile

import canmatrix.formats

HERE = os.path.dirname(os.path.abspath(__file__))
GEN = os.path.join(HERE, "..", "can", "gen_dbc.py")
HIL_SCENARIO = os.path.join(HERE, "..", "..", "config", "hil_feasible_eq29_1d.toml")
failures = []


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def gen(*args):
    return subprocess.run(["/usr/bin/python3", GEN, *args], capture_output=True, text=True)


def main():
    nodes, controller = [3, 100, 127], 0x7E
    r = gen("--node-ids", ",".join(map(str, nodes)), "--controller-id", hex(controller))
    check(r.returncode == 0, f"generated for nodes {nodes} ({r.stderr.strip()})")
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "bench.dbc")
        with open(path, "w") as f:
            f.write(r.stdout)
        db = canmatrix.formats.loadp_flat(path)
    ids = {f.arbitration_id.id: f.name for f in db.frames}
    for n in nodes:
        for base, kind in ((0x700, "HEARTBEAT"), (0x280, "STATUS"), (0x080, "EMCY")):
            check(ids.get(base + n) == f"{kind}_N{n}", f"0x{base + n:03x} is {kind}_N{n}: {ids.get(base + n)}")
    others = [name for name in ids.values() if name.endswith(tuple(f"_N{n}" for n in range(1, 128) if n not in nodes))]
    check(not others, f"no other node's frames ({others})")
    check(ids.get(0x700 + controller) == "HEARTBEAT_CONTROLLER", f"controller heartbeat at 0x{0x700 + controller:03x}")
    # 3 per node + NMT, SYNC, the FD frame, 4 setpoint groups and the controller's heartbeat.
    check(len(ids) == 3 * len(nodes) + 8, f"{len(ids)} frames, expected {3 * len(nodes) + 8}")
    for bad, why in (("0,5", "0"), ("5,128", "128"), ("5,5", "repeated")):
        r = gen("--node-ids", bad)
        check(r.returncode != 0 and bad in r.stderr, f"--node-ids {bad} ({why}) refused: {r.stderr.strip()[-90:]}")
    r = gen("--node-ids", "5,126", "--controller-id", "126")
    check(r.returncode != 0 and "126" in r.stderr, f"a driver at the controller's ID refused: {r.stderr.strip()[-80:]}")
    if len(sys.argv) > 1:
        check_config(sys.argv[1])
    return 1 if failures else 0


def check_config(controller):
    # A bench of the HIL scenario with its drivers at 3 and 100, the controller at 0x7E and 0.02 A/count: the
    # DBC must be the one those three settings give when passed by hand.
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "bench.toml")
        with open(path, "w") as f:
            f.write(f'include = "{HIL_SCENARIO}"\n[can]\nnode_ids = [100, 3]\ncoil_nodes = [3, 100]\n'
                    'controller_node_id = 126\ncurrent_scale_a_per_count = 0.02\n')
        r = gen("--config", path, "--controller", controller)
        by_hand = gen("--node-ids", "3,100", "--controller-id", "126", "--scale", "0.02")
        check(r.returncode == 0 and by_hand.returncode == 0 and r.stdout == by_hand.stdout,
              f"--config gives the DBC of its [can] node_ids, controller_node_id and scale ({r.stderr.strip()})")
        with open(path, "a") as f:
            f.write("heartbeat_period_s = -1\n")
        r = gen("--config", path, "--controller", controller)
        check(r.returncode != 0 and "heartbeat_period_s" in r.stderr and not r.stdout,
              f"a configuration the controller refuses is refused, naming the key: {r.stderr.strip()[-120:]}")


if __name__ == "__main__":
    sys.exit(main())
