#!/usr/bin/python3
"""Writes the CAN fuzzers' seed corpora (corpus/<target>/): valid frames of every message of the coil
protocol (docs/can-protocol.md), a supervisor's stream of them, error frames and candump lines, in the
harnesses' input layout (can_fuzz_input.hpp, docs/fuzzing.md).

Encoded here with Python's struct and the independent E2E reference (drivers/tests/e2e_reference.py), not
with the project's encoder, so that drivers_can_unit_test (drivers_FuzzCorpus.*) checks the C++ decoders
against it. Rerun after a protocol change:

  /usr/bin/python3 drivers/fuzz/make_can_corpus.py [DIR]     (default: drivers/fuzz/corpus)
"""
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
from corpus_files import output_dir, write_seeds  # noqa: E402
from e2e_reference import e2e_crc  # noqa: E402

FIX_CRC = 0x01      # mode bit 0: the harness rewrites the E2E CRC of protected frames
FIX_COUNTER = 0x02  # mode bit 1 (supervisor): alive counters in sequence per identifier, from 0
EXPECT_START = 0x04  # mode bit 2 (supervisor): expect_start() before the stream, as the controller starts

# CiA 301 values and the protocol's identifiers (docs/can-protocol.md, Identifiers and Frame layouts).
NMT_START, NMT_STOP, NMT_PREOP, NMT_RESET_NODE, NMT_RESET_COMM = 0x01, 0x02, 0x80, 0x81, 0x82
BOOT_UP, STOPPED, OPERATIONAL, PRE_OPERATIONAL = 0x00, 0x04, 0x05, 0x7F


def frame(can_id, payload, fd=False):
    """The harness's frame: identifier (2 bytes, little-endian), FD flag and length, payload."""
    return struct.pack("<HB", can_id, (0x80 if fd else 0) | len(payload)) + bytes(payload)


def protect(can_id, body, counter, high_nibble=0):
    """body + the E2E trailer: counter byte (high nibble message-specific) and the CRC-8."""
    payload = bytes(body) + bytes([(high_nibble << 4) | counter, 0])
    return payload[:-1] + bytes([e2e_crc(can_id, payload)])


def pack12(values):
    """Signed 12-bit values, little-endian bit order: value k in bits 12k..12k+11."""
    bits = 0
    for k, v in enumerate(values):
        bits |= (v & 0xFFF) << (12 * k)
    return bits.to_bytes((12 * len(values) + 7) // 8, "little")


def setpoint_group(group, counts, counter):
    can_id = 0x200 + group
    # bytes 0..5 the four currents, byte 6 the counter (bits 48..51, reserved 52..55 zero), byte 7 the CRC
    return can_id, protect(can_id, pack12(counts), counter)


def setpoint_fd(counts, counter):
    # bytes 0..23 sixteen currents, 24..29 reserved, byte 30 the counter, byte 31 the CRC
    return 0x200, protect(0x200, pack12(counts) + bytes(6), counter)


def heartbeat(node, state, flags, counter):
    can_id = 0x700 + node
    return can_id, protect(can_id, struct.pack("<BH", state, flags), counter)


def status(node, channel, current_counts, temperature_c, flags, supply_counts, counter):
    can_id = 0x280 + node
    body = struct.pack("<hbHB", current_counts, temperature_c, flags, supply_counts)
    return can_id, protect(can_id, body, counter, high_nibble=channel)


def emcy(node, code, register, channel, detail, counter):
    can_id = 0x080 + node
    return can_id, protect(can_id, struct.pack("<HBBH", code, register, channel, detail), counter)


def one(mode, id_payload, fd=False):
    can_id, payload = id_payload
    return bytes([mode]) + frame(can_id, payload, fd)


def stream(frames, mode=FIX_CRC | FIX_COUNTER):
    """A supervisor input: every protected identifier's counters run 0, 1, 2, ... in stream order, as
    FIX_COUNTER would rewrite them, so the seed is the same with and without the fix-ups."""
    return bytes([mode]) + b"".join(frame(i, p) for i, p in frames)


def supervisor_seeds():
    # The harness's link: nodes 1, 2, 3 and 127, controller 0x7E (fuzz_decoders.cpp).
    nodes = (1, 2, 3, 127)
    start = [heartbeat(n, BOOT_UP, 0, 0) for n in nodes] + [heartbeat(n, OPERATIONAL, 0, 1) for n in nodes]
    running = [status(1, 0, 150, 35, 0, 96, 0), status(2, 0, -150, 36, 0, 96, 0),
               status(3, 15, 2047, 40, 0, 97, 0), status(127, 1, 0, 30, 0, 95, 0),
               heartbeat(1, OPERATIONAL, 0, 2), status(1, 0, 151, 35, 0, 96, 1)]
    fault = [emcy(2, 0x2310, 0x03, 0, 2200, 0), heartbeat(2, STOPPED, 0x0101, 2),
             emcy(2, 0x0000, 0x00, 0xFF, 0, 1)]
    lost_controller = [heartbeat(n, STOPPED, 0x0120, 0) for n in nodes] + [emcy(3, 0xFF02, 0x11, 0xFF, 3, 0)]
    # The controller's start-up: nodes left latched by a lost controller get a reset, then a start on
    # their boot-up; nodes booting after the controller get a start (docs/can-protocol.md, NMT states).
    reset_and_boot = [heartbeat(n, STOPPED, 0x0120, 0) for n in nodes] + [heartbeat(n, BOOT_UP, 0, 1) for n in nodes]
    started = EXPECT_START | FIX_CRC | FIX_COUNTER
    return {
        "start_late_nodes": stream(start, started),
        "start_after_lost_controller": stream(reset_and_boot, started),
        "start": stream(start),
        "running": stream(start + running),
        "emergency": stream(start + fault),
        "lost_controller": stream(lost_controller),
    }


def error_frame(can_class, data):
    """The error class (the error frame's can_id without CAN_ERR_FLAG, 4 bytes little-endian), 8 bytes."""
    return struct.pack("<I", can_class) + bytes(data)


def candump_line(stamp_s, interface, can_id, payload, fd=False):
    """'(stamp) interface ID#DATA' (classic) or 'ID##<flags>DATA' (FD, flags 1: bit-rate switch)."""
    return f"({stamp_s:.6f}) {interface} {can_id:03X}{'##1' if fd else '#'}{bytes(payload).hex().upper()}".encode()


def seeds():
    tx_timeout, crtl, busoff, restarted, cnt = 0x001, 0x004, 0x040, 0x100, 0x200  # linux/can/error.h
    rx_warning, tx_warning, rx_passive, tx_passive, active = 0x04, 0x08, 0x10, 0x20, 0x40
    return {
        "setpoint_group": {
            f"group{g}_counter{c}": one(FIX_CRC, setpoint_group(g, counts, c))
            for g, counts, c in ((1, (0, 0, 0, 0), 0), (2, (2047, -2047, 1, -1), 14),
                                 (3, (100, -200, 300, -400), 7), (4, (-2047, 2047, 0, 5), 1))
        },
        "setpoint_fd": {
            "zero": one(FIX_CRC, setpoint_fd([0] * 16, 0), fd=True),
            "ramp": one(FIX_CRC, setpoint_fd([128 * k - 1000 for k in range(16)], 9), fd=True),
            "extremes": one(FIX_CRC, setpoint_fd([2047, -2047] * 8, 14), fd=True),
        },
        "sync": {f"counter{c}": one(0, (0x080, bytes([c]))) for c in (0, 7, 14)},
        "nmt": {
            name: one(0, (0x000, bytes([cmd, node])))
            for name, cmd, node in (("start_all", NMT_START, 0), ("stop_all", NMT_STOP, 0),
                                    ("preop_1", NMT_PREOP, 1), ("reset_node_127", NMT_RESET_NODE, 127),
                                    ("reset_comm_all", NMT_RESET_COMM, 0))
        },
        "heartbeat": {
            "boot_up_1": one(FIX_CRC, heartbeat(1, BOOT_UP, 0, 0)),
            "operational_2": one(FIX_CRC, heartbeat(2, OPERATIONAL, 0, 5)),
            "preop_127": one(FIX_CRC, heartbeat(127, PRE_OPERATIONAL, 0, 14)),
            "stopped_latched_3": one(FIX_CRC, heartbeat(3, STOPPED, 0x0120, 3)),
            "controller_7f": one(FIX_CRC, heartbeat(0x7F, OPERATIONAL, 0, 1)),
        },
        "status": {
            "node1_ch0": one(FIX_CRC, status(1, 0, 150, 35, 0, 96, 0)),
            "node2_ch15_cold": one(FIX_CRC, status(2, 15, -32767, -40, 0x0004, 40, 14)),
            "node127_overcurrent": one(FIX_CRC, status(127, 3, 32767, 90, 0x0103, 255, 6)),
        },
        "emcy": {
            "overcurrent_1": one(FIX_CRC, emcy(1, 0x2310, 0x03, 0, 2200, 0)),
            "watchdog_2": one(FIX_CRC, emcy(2, 0xFF02, 0x11, 0xFF, 3, 4)),
            "heartbeat_lost_3": one(FIX_CRC, emcy(3, 0x8130, 0x11, 0xFF, 0, 14)),
            "reset_127": one(FIX_CRC, emcy(127, 0x0000, 0x00, 0xFF, 0, 9)),
        },
        "supervisor": supervisor_seeds(),
        "error_frame": {
            "bus_off": error_frame(busoff, [0] * 8),
            "restarted": error_frame(restarted, [0] * 8),
            "tx_timeout": error_frame(tx_timeout, [0] * 8),
            "error_passive": error_frame(crtl | cnt, [0, rx_passive | tx_passive, 0, 0, 0, 0, 128, 127]),
            "warning": error_frame(crtl | cnt, [0, rx_warning | tx_warning, 0, 0, 0, 0, 96, 97]),
            "back_to_active": error_frame(crtl, [0, active, 0, 0, 0, 0, 0, 0]),
        },
        "candump": {
            # candump -L lines (can-utils) of protocol frames; the last with python-can's direction flag.
            "setpoint_group": candump_line(1700000000.123456, "can0", *setpoint_group(1, (10, 0, 0, 0), 3)),
            "setpoint_fd": candump_line(1700000000.223456, "can0", *setpoint_fd([0] * 16, 0), fd=True),
            "heartbeat": candump_line(0.0001, "vcan0", *heartbeat(1, OPERATIONAL, 0, 3)),
            "status": candump_line(12.5, "can1", *status(3, 15, -20, 25, 0, 96, 2)),
            "sync_direction": candump_line(1700000001.0, "can0", 0x080, bytes([5])) + b" R",
        },
    }


def main():
    out = output_dir(os.path.join(HERE, "corpus"))
    for target, files in seeds().items():
        write_seeds(os.path.join(out, target), files)


if __name__ == "__main__":
    main()
