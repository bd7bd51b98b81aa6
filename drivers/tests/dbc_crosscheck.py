#!/usr/bin/python3
"""Cross-checks the project's CAN codec against drivers/can/ema_coils.dbc with independent readers.

python-can reads and writes the frames (candump log format), canmatrix decodes and encodes the signals
from the DBC file, and the E2E CRC is recomputed here from its definition (CRC-8/SAE-J1850, poly 0x1D,
init 0xFF, xorout 0xFF, over data ID low byte, data ID high byte, payload without the CRC byte; data ID =
0xE000 + identifier). Both directions:
  1. ema-canframe encodes a set of messages; every DBC signal decoded here must equal the value the
     project meant, and every E2E_CRC must equal the CRC computed here;
  2. every message of the DBC is encoded here with random signal values; ema-canframe must decode every
     signal to the same value, and must reject the corrupted and mis-sized variants.
  3. with EMACTL, the frames of 2 decoded by emactl decode as CSV (one row per frame, a column per DBC
     signal name): every cell must equal the value encoded here, every rejection must be named.
Usage: dbc_crosscheck.py EMA_CANFRAME DBC_FILE WORK_DIR [EMACTL]
"""
import csv
import os
import random
import subprocess
import sys

import can
import canmatrix
import canmatrix.formats
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_reference import e2e_crc  # noqa: E402

CRC_SIGNAL = "E2E_CRC"
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL:", msg)


def has_crc(frame):
    return any(s.name == CRC_SIGNAL for s in frame.signals)


def parse_signal_line(line):
    name, *fields = line.split()
    values = {}
    for f in fields:
        k, v = f.split("=", 1)
        values[k] = v
    return name, values


def close(a, b):
    return abs(float(a) - float(b)) <= 1e-9 * max(1.0, abs(float(a)))


def frame_of(db, can_id):
    return db.frame_by_id(canmatrix.ArbitrationId(id=can_id, extended=False))


def project_to_python(tool, db, work):
    frames_log, expect_txt = os.path.join(work, "project.log"), os.path.join(work, "project_expect.txt")
    subprocess.run([tool, "encode", frames_log, expect_txt], check=True)
    messages = list(can.CanutilsLogReader(frames_log))
    expected = [parse_signal_line(l) for l in open(expect_txt) if l.strip()]
    if len(messages) != len(expected) or not messages:
        fail(f"project wrote {len(messages)} frames but {len(expected)} expectations")
    checked = 0
    for msg, (name, values) in zip(messages, expected):
        frame = frame_of(db, msg.arbitration_id)
        if frame is None:
            fail(f"{name}: identifier 0x{msg.arbitration_id:03X} is not in the DBC")
            continue
        if frame.name != name:
            fail(f"0x{msg.arbitration_id:03X}: DBC calls it {frame.name}, project {name}")
        if bool(msg.is_fd) != bool(frame.is_fd) or len(msg.data) != frame.size:
            fail(f"{name}: project sent fd={msg.is_fd} len={len(msg.data)}, DBC says fd={frame.is_fd} "
                 f"len={frame.size}")
            continue
        decoded = frame.decode(bytes(msg.data))
        dbc_names = {s.name for s in frame.signals}
        missing = dbc_names - set(values) - {CRC_SIGNAL}
        extra = set(values) - dbc_names
        if missing or extra:
            fail(f"{name}: signals only in DBC {sorted(missing)}, only in project {sorted(extra)}")
        for sig_name, dec in decoded.items():
            if sig_name == CRC_SIGNAL:
                want = e2e_crc(msg.arbitration_id, msg.data)
                if int(dec.raw_value) != want:
                    fail(f"{name}: E2E_CRC 0x{int(dec.raw_value):02X}, recomputed 0x{want:02X}")
                checked += 1
            elif sig_name in values:
                if not close(dec.phys_value, values[sig_name]):
                    fail(f"{name}.{sig_name}: DBC decodes {dec.phys_value}, project meant {values[sig_name]}")
                checked += 1
    print(f"project -> python: {len(messages)} frames, {checked} signals compared")


def random_raw(rng, frame, sig):
    lo, hi = (-(1 << (sig.size - 1)), (1 << (sig.size - 1)) - 1) if sig.is_signed else (0, (1 << sig.size) - 1)
    if sig.name.endswith("_Current") and sig.size == 12:
        lo, hi = -2047, 2047  # -2048 is outside the protocol's symmetric range
    if sig.name in ("E2E_Counter", "SYNC_Counter"):
        lo, hi = 0, 14
    if sig.name in ("Reserved",):
        return 0
    if sig.name == "NMT_Command":
        return rng.choice([1, 2, 128, 129, 130])
    if sig.name == "NMT_NodeId":
        return rng.randint(0, 127)
    if sig.name == "HB_State":
        return rng.choice([0, 4, 5, 127])
    # Hit the extremes as well as the middle.
    return rng.choice([lo, hi, rng.randint(lo, hi), rng.randint(lo, hi)])


def python_to_project(tool, db, work):
    rng = random.Random(0xE2E1D)
    frames_log = os.path.join(work, "python.log")
    expected = []  # (name, {signal: phys} or None, expected error)
    with can.CanutilsLogWriter(frames_log, channel="vcan0") as writer:
        t = 0.0
        for rep in range(3):
            for frame in sorted(db.frames, key=lambda f: f.arbitration_id.id):
                can_id = frame.arbitration_id.id
                raw = {s.name: random_raw(rng, frame, s) for s in frame.signals}
                if CRC_SIGNAL in raw:
                    raw[CRC_SIGNAL] = 0
                phys = {s.name: s.raw2phys(raw[s.name]) for s in frame.signals}
                # canmatrix's Frame.encode takes raw values; the expectation is the physical value.
                data = bytearray(frame.encode(raw))
                if has_crc(frame):
                    data[-1] = e2e_crc(can_id, data)
                t += 0.001
                msg = can.Message(timestamp=t, arbitration_id=can_id, is_extended_id=False, data=data,
                                  is_fd=bool(frame.is_fd), bitrate_switch=bool(frame.is_fd))
                writer.on_message_received(msg)
                values = {k: v for k, v in phys.items() if k != CRC_SIGNAL}
                expected.append((frame.name, values, None))
                if rep == 0 and has_crc(frame):
                    bad = bytearray(data)
                    bad[0] ^= 0x01
                    writer.on_message_received(can.Message(
                        timestamp=t, arbitration_id=can_id, is_extended_id=False, data=bad,
                        is_fd=bool(frame.is_fd), bitrate_switch=bool(frame.is_fd)))
                    expected.append((frame.name, None, "wrong E2E CRC"))
                if rep == 0 and not frame.is_fd:
                    writer.on_message_received(can.Message(
                        timestamp=t, arbitration_id=can_id, is_extended_id=False, data=data[:-1] + b"\0\0"
                        if len(data) < 8 else data[:-1], is_fd=False))
                    expected.append((frame.name, None, "wrong length"))
    python_to_emactl.log_and_expected = (frames_log, expected)
    out = subprocess.run([tool, "decode", frames_log], check=True, capture_output=True, text=True).stdout
    lines = [l for l in out.splitlines() if l.strip()]
    if len(lines) != len(expected):
        fail(f"project decoded {len(lines)} lines for {len(expected)} frames")
    compared = 0
    for line, (name, values, error) in zip(lines, expected):
        got_name, got = parse_signal_line(line)
        if error is not None:
            if got.get("error", "").replace("_", " ") != error:
                fail(f"{name}: expected rejection '{error}', project said: {line}")
            continue
        if got_name != name or "error" in got:
            fail(f"{name}: project decoded {line}")
            continue
        for sig_name, want in values.items():
            if sig_name not in got:
                fail(f"{name}.{sig_name}: project did not decode it")
            elif not close(got[sig_name], want):
                fail(f"{name}.{sig_name}: python encoded {want}, project decoded {got[sig_name]}")
            compared += 1
    print(f"python -> project: {len(expected)} frames, {compared} signals compared")


def frame_formats(dbc_path, db):
    """The frame format as Vector's attributes give it (and canmatrix reads it): the FD frame, 0x200, is
    StandardCAN_FD with the bit-rate switch, every other frame classic; the bus is declared "CAN FD"
    (canmatrix does not read a string attribute value with a space back, so that one is read off the
    file, in the form canmatrix itself writes for a bus with FD frames)."""
    for f in db.frames:
        want_fd = f.arbitration_id.id == 0x200
        fmt = f.attributes.get("VFrameFormat", "StandardCAN")
        if bool(f.is_fd) != want_fd or fmt != ("StandardCAN_FD" if want_fd else "StandardCAN"):
            fail(f"{f.name}: is_fd {f.is_fd}, VFrameFormat {fmt!r}")
        if want_fd and f.attributes.get("CANFD_BRS") != "1":
            fail(f"{f.name}: CANFD_BRS {f.attributes.get('CANFD_BRS')!r}, the controller sends it with BRS")
    text = open(dbc_path).read()
    if 'BA_DEF_ "BusType" STRING' not in text or 'BA_ "BusType" "CAN FD";' not in text:
        fail('no network attribute BusType "CAN FD"')
    print(f"frame formats: {sum(1 for f in db.frames if f.is_fd)} FD frame with BRS, "
          f"{sum(1 for f in db.frames if not f.is_fd)} classic, bus CAN FD")


def python_to_emactl(emactl, db):
    """The frames python_to_project wrote, decoded by emactl decode to CSV."""
    frames_log, expected = python_to_emactl.log_and_expected
    out = subprocess.run([emactl, "decode", frames_log], check=True, capture_output=True, text=True).stdout
    rows = list(csv.DictReader(out.splitlines()))
    names = {s.name for f in db.frames for s in f.signals} - {CRC_SIGNAL}
    header = set(rows[0].keys()) if rows else set()
    if not names <= header:
        fail(f"emactl decode: CSV lacks the DBC signals {sorted(names - header)}")
    if len(rows) != len(expected):
        fail(f"emactl decode: {len(rows)} rows for {len(expected)} frames")
    compared = 0
    for row, (name, values, error) in zip(rows, expected):
        if error is not None:
            if row["error"] != error:
                fail(f"emactl decode {name}: expected rejection '{error}', row says '{row['error']}'")
            continue
        if row["message"] != name or row["error"]:
            fail(f"emactl decode {name}: row {row['message']} error '{row['error']}'")
            continue
        for sig_name, want in values.items():
            if row.get(sig_name, "") == "" or not close(row[sig_name], want):
                fail(f"emactl decode {name}.{sig_name}: python encoded {want}, CSV has '{row.get(sig_name)}'")
            compared += 1
        stray = [k for k in names - set(values) if row.get(k)]
        if stray:
            fail(f"emactl decode {name}: cells of other messages' signals filled: {stray}")
    print(f"python -> emactl decode: {len(rows)} rows, {compared} cells compared")


def main():
    tool, dbc, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    db = canmatrix.formats.loadp_flat(dbc)
    frame_formats(dbc, db)
    project_to_python(tool, db, work)
    python_to_project(tool, db, work)
    if len(sys.argv) > 4:
        python_to_emactl(sys.argv[4], db)
    if failures:
        print(f"{len(failures)} mismatches")
        return 1
    print("DBC cross-check passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
