#!/usr/bin/python3
"""Writes the fuzzer's seed corpus: valid telemetry datagrams (docs/telemetry.md) of both kinds, every
axis count and a spread of coil counts, each with a correct CRC-32. Rerun after a format change:

    /usr/bin/python3 drivers/telemetry/fuzz/gen_corpus.py drivers/telemetry/fuzz/corpus
"""
import math
import os
import struct
import sys
import zlib


def header(kind, payload_len, session, seq, t_ns):
    return b"EMAT" + struct.pack("<BBHIIq", 1, kind, payload_len, session, seq, t_ns)


def sample(axes, coils, state, faults, seq):
    p = struct.pack("<BBBBBBHII", axes, coils, state, 1 if state == 3 else 0, 0x02, 0 if state == 3 else 0x08, 0,
                    faults, 0)
    for v in range(9):  # y, yd, e, u, uraw, vhat, vfhat, workspace min, workspace max
        p += struct.pack("<3d", *[(1e-3 * (v + 1) * (k + 1) if k < axes else 0.0) for k in range(3)])
    p += struct.pack("<12d", 1e-2, 100.0, 0.0105, 0.004, 4e-6, 1.7, 41, 120, 900, 6, 30, 210)
    p += struct.pack("<4Q", 1000 * seq, 2, 0, 0)
    for j in range(coils):
        p += struct.pack("<3d", 0.1 * j - 0.5, 5.0, math.nan if j % 2 else 35.0 + j)
    body = header(1, len(p), 0xC0FFEE, seq, seq * 10_000_000) + p
    return body + struct.pack("<I", zlib.crc32(body))


def event(kind, frm, to, faults, new, seq):
    p = struct.pack("<BBBBIII", kind, frm, to, 0, faults, new, 0)
    body = header(2, len(p), 0xC0FFEE, seq, seq * 1_000_000) + p
    return body + struct.pack("<I", zlib.crc32(body))


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    seeds = {}
    for axes in (1, 2, 3):
        for coils in (1, 4, 16):
            seeds[f"sample_{axes}axes_{coils}coils"] = sample(axes, coils, 3, 0, axes * coils)
    seeds["sample_fault"] = sample(2, 4, 5, 0x10, 99)
    seeds["event_start"] = event(1, 255, 1, 0, 0, 0)
    seeds["event_state"] = event(1, 2, 3, 0, 0, 1)
    seeds["event_fault"] = event(2, 3, 5, 0x12, 0x10, 2)
    seeds["event_reset"] = event(3, 5, 1, 0, 0, 3)
    for name, b in seeds.items():
        with open(os.path.join(out, name + ".bin"), "wb") as f:
            f.write(b)


if __name__ == "__main__":
    main()
