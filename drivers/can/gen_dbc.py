#!/usr/bin/python3
"""Writes ema_coils.dbc, the DBC description of the coil-driver protocol (docs/can-protocol.md).

Usage: gen_dbc.py [--nodes N | --node-ids ID,ID,...] [--controller-id ID] [--scale A_PER_COUNT] > FILE.dbc
       gen_dbc.py --config BENCH.toml [--controller PATH] > FILE.dbc
The committed ema_coils.dbc is the output for the defaults (nodes 1..16, controller 0x7F, 0.01 A/count);
a test checks that it is up to date. A bench whose node IDs are others (any of 1..127) gets its own file
with --node-ids, or straight from its configuration with --config: the controller (`ema-controller` on
PATH, or --controller) validates the file with --check-config, includes resolved, and its `[can]
node_ids`, `controller_node_id` and `current_scale_a_per_count` as it read them make the DBC. A
configuration the controller refuses is refused here with the controller's message.

The frame format follows Vector's attribute definitions, which CANdb++, CANoe, canmatrix and cantools
read: the message attribute VFrameFormat (0 StandardCAN, 1 ExtendedCAN, 14 StandardCAN_FD, 15
ExtendedCAN_FD; the values between are reserved), CANFD_BRS (bit-rate switch, 1 on the FD frame, which
the controller sends with BRS) and the network attribute BusType "CAN FD" (the bus carries both formats).
"""
import argparse
import re
import subprocess
import sys

HEADER = """VERSION "ema_coils 1"

NS_ :
    BA_
    BA_DEF_
    BA_DEF_DEF_
    VAL_

BS_:

BU_: Controller Driver
"""


def sig(name, start, length, signed, factor=1, offset=0, lo=None, hi=None, unit="", rx="Driver"):
    if lo is None:
        raw_lo, raw_hi = ((-(1 << (length - 1)), (1 << (length - 1)) - 1) if signed else (0, (1 << length) - 1))
        lo, hi = raw_lo * factor + offset, raw_hi * factor + offset
    return (f' SG_ {name} : {start}|{length}@1{"-" if signed else "+"} ({factor:g},{offset:g}) '
            f'[{lo:g}|{hi:g}] "{unit}" {rx}')


def e2e(start_byte, rx, high_nibble=None):
    bit = 8 * start_byte
    out = [sig("E2E_Counter", bit, 4, False, lo=0, hi=14, rx=rx)]
    if high_nibble:
        out.append(sig(high_nibble, bit + 4, 4, False, rx=rx))
    out.append(sig("E2E_CRC", bit + 8, 8, False, rx=rx))
    return out


def message(can_id, name, dlc, sender, signals, comment):
    return can_id, name, dlc, sender, signals, comment


def build(nodes, controller_id, scale):
    amp_lo, amp_hi = -2047 * scale, 2047 * scale
    msgs = []
    msgs.append(message(0x000, "NMT", 2, "Controller",
                        [sig("NMT_Command", 0, 8, False), sig("NMT_NodeId", 8, 8, False, lo=0, hi=127)],
                        "Network management (CiA 301): command specifier, node ID (0 = all nodes)."))
    msgs.append(message(0x080, "SYNC", 1, "Controller", [sig("SYNC_Counter", 0, 8, False, lo=0, hi=14)],
                        "Apply, all drivers at once, the setpoints if for each setpoint frame a driver needs the newest frame since the previous SYNC that passed its E2E check carries SYNC_Counter; frames failing the check are counted and change nothing."))
    fd = [sig(f"Coil{k + 1}_Current", 12 * k, 12, True, scale, lo=amp_lo, hi=amp_hi, unit="A")
          for k in range(16)]
    msgs.append(message(0x200, "SETPOINT_FD", 32, "Controller", fd + e2e(30, "Driver"),
                        "All coil current setpoints in one CAN FD frame; bytes 24..29 reserved (0)."))
    for g in range(1, 5):
        cur = [sig(f"Coil{4 * (g - 1) + j + 1}_Current", 12 * j, 12, True, scale, lo=amp_lo, hi=amp_hi,
                   unit="A") for j in range(4)]
        msgs.append(message(0x200 + g, f"SETPOINT_G{g}", 8, "Controller", cur + e2e(6, "Driver", "Reserved"),
                            f"Current setpoints of coils {4 * g - 3}..{4 * g}."))
    for n in nodes:
        msgs.append(message(0x080 + n, f"EMCY_N{n}", 8, "Driver", [
            sig("EMCY_ErrorCode", 0, 16, False, rx="Controller"),
            sig("EMCY_ErrorRegister", 16, 8, False, rx="Controller"),
            sig("EMCY_Channel", 24, 8, False, rx="Controller"),
            sig("EMCY_Detail", 32, 16, False, rx="Controller")] + e2e(6, "Controller"),
            f"Emergency of driver node {n} (CiA 301 layout in bytes 0..2)."))
        msgs.append(message(0x280 + n, f"STATUS_N{n}", 8, "Driver", [
            sig("Status_Current", 0, 16, True, scale, unit="A", rx="Controller"),
            sig("Status_Temperature", 16, 8, True, unit="degC", rx="Controller"),
            sig("Status_ErrorFlags", 24, 16, False, rx="Controller"),
            sig("Status_Supply", 40, 8, False, 0.25, unit="V", rx="Controller")] +
            e2e(6, "Controller", "Status_Channel"),
            f"Status of one output channel of driver node {n}."))
        msgs.append(message(0x700 + n, f"HEARTBEAT_N{n}", 5, "Driver", [
            sig("HB_State", 0, 8, False, rx="Controller"),
            sig("HB_ErrorFlags", 8, 16, False, rx="Controller")] + e2e(3, "Controller"),
            f"Heartbeat of driver node {n}: NMT state, error flags."))
    msgs.append(message(0x700 + controller_id, "HEARTBEAT_CONTROLLER", 5, "Controller", [
        sig("HB_State", 0, 8, False), sig("HB_ErrorFlags", 8, 16, False)] + e2e(3, "Driver"),
        "Heartbeat of the controller."))
    return sorted(msgs)


def node_ids(text):
    ids = [int(x, 0) for x in text.split(",") if x.strip()]
    bad = [i for i in ids if not 1 <= i <= 127]
    if bad or not ids or len(set(ids)) != len(ids):
        raise argparse.ArgumentTypeError(f"{text!r}: node IDs must be distinct, in 1..127 (bad: {bad})")
    return sorted(ids)


def from_config(path, controller):
    """(node IDs, controller ID, A per count) of a configuration, as the controller reads it."""
    try:
        r = subprocess.run([controller, "--check-config", path], capture_output=True, text=True)
    except OSError as e:
        sys.exit(f"gen_dbc.py: cannot run the controller {controller!r} to read {path}: {e.strerror}")
    if r.returncode != 0:
        sys.exit(f"gen_dbc.py: {path} refused by the controller (exit {r.returncode}): "
                 f"{(r.stderr or r.stdout).strip()}")
    # --check-config prints every setting as read, e.g. "  can.node_ids = [1, 2] " and
    # "  can.current_scale_a_per_count = 0.01 A (default)".
    values = dict(re.findall(r"^\s*can\.(node_ids|controller_node_id|current_scale_a_per_count) = (.+?)\s*$",
                             r.stdout, re.M))
    if "node_ids" not in values:
        sys.exit(f"gen_dbc.py: {path} has no [can] section: no node IDs to describe")
    try:
        ids = node_ids(values["node_ids"].split("(")[0].strip().strip("[]"))
        controller_id = int(values["controller_node_id"].split()[0], 0)
        scale = float(values["current_scale_a_per_count"].split()[0])
    except (KeyError, ValueError, argparse.ArgumentTypeError) as e:
        sys.exit(f"gen_dbc.py: {path}: cannot read the controller's [can] settings from --check-config: {e}")
    return ids, controller_id, scale


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nodes", type=int, default=16, help="nodes 1..N")
    ap.add_argument("--node-ids", type=node_ids, help="the configured node IDs, comma separated (1..127)")
    ap.add_argument("--controller-id", type=lambda s: int(s, 0), default=0x7F)
    ap.add_argument("--scale", type=float, default=0.01)
    ap.add_argument("--config", help="a bench configuration (TOML): its [can] node_ids, controller_node_id "
                                     "and current_scale_a_per_count, as the controller reads them")
    ap.add_argument("--controller", default="ema-controller",
                    help="the ema-controller that reads --config (default: on PATH)")
    a = ap.parse_args()
    if a.config:
        given = [f for f, v in (("--nodes", a.nodes != 16), ("--node-ids", a.node_ids),
                                ("--controller-id", a.controller_id != 0x7F), ("--scale", a.scale != 0.01)) if v]
        if given:
            ap.error(f"--config gives the nodes, the controller's ID and the scale; {', '.join(given)} is not "
                     "taken with it")
        a.node_ids, a.controller_id, a.scale = from_config(a.config, a.controller)
    nodes = a.node_ids if a.node_ids else list(range(1, a.nodes + 1))
    if a.controller_id in nodes or not 1 <= a.controller_id <= 127:
        ap.error(f"--controller-id {a.controller_id}: must be in 1..127 and not a driver's ID")
    msgs = build(nodes, a.controller_id, a.scale)
    out = [HEADER]
    for can_id, name, dlc, sender, signals, _ in msgs:
        out.append(f"BO_ {can_id} {name}: {dlc} {sender}")
        out.extend(signals)
        out.append("")
    for can_id, _, _, _, _, comment in msgs:
        out.append(f'CM_ BO_ {can_id} "{comment}";')
    formats = ["StandardCAN", "ExtendedCAN"] + ["reserved"] * 12 + ["StandardCAN_FD", "ExtendedCAN_FD"]
    out.append('BA_DEF_ "BusType" STRING ;')
    out.append('BA_DEF_ BO_ "VFrameFormat" ENUM ' + ",".join(f'"{f}"' for f in formats) + ";")
    out.append('BA_DEF_ BO_ "CANFD_BRS" ENUM "0","1";')
    out.append('BA_DEF_DEF_ "BusType" "CAN FD";')
    out.append('BA_DEF_DEF_ "VFrameFormat" "StandardCAN";')
    out.append('BA_DEF_DEF_ "CANFD_BRS" "1";')
    out.append('BA_ "BusType" "CAN FD";')
    out.append(f'BA_ "VFrameFormat" BO_ 512 {formats.index("StandardCAN_FD")};')
    out.append('BA_ "CANFD_BRS" BO_ 512 1;')
    out.append('VAL_ 0 NMT_Command 1 "Start" 2 "Stop" 128 "EnterPreOperational" 129 "ResetNode" '
               '130 "ResetCommunication" ;')
    for can_id, name, _, _, _, _ in msgs:
        if name.startswith("HEARTBEAT"):
            out.append(f'VAL_ {can_id} HB_State 0 "BootUp" 4 "Stopped" 5 "Operational" 127 "PreOperational" ;')
    print("\n".join(out))


if __name__ == "__main__":
    main()
