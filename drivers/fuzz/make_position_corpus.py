#!/usr/bin/python3
"""Writes the position-datagram fuzzer's seed corpus (corpus/position_datagram/): valid version-1 and version-2
datagrams (docs/position-datagram.md), each after the harness's mode byte (bit 0: fix up the CRC, bit 1:
fix up the tag, bit 2: decode with the test key; fuzz_position_datagram.cpp).

Written with Python's own struct, zlib.crc32 and hmac, not with the project's encoder, so that
drivers_udp_test (CommittedSeedsFromAnIndependentEncoder...) checks the C++ code against it. The test key
is the 32 bytes 0x00, 0x01, ..., 0x1f.

  /usr/bin/python3 drivers/fuzz/make_position_corpus.py [DIR]
"""
import hashlib
import hmac
import os
import struct
import sys
import zlib

from corpus_files import output_dir, write_seeds

TEST_KEY = bytes(range(32))
MAGIC = 0x50414D45  # "EMAP"


def datagram(version, axes, sequence, stamp_ns, position_m, quality):
    slots = list(position_m) + [0.0] * (3 - len(position_m))
    body = struct.pack("<IBBHIq3dfI", MAGIC, version, axes, 0, sequence, stamp_ns, *slots, quality, 0)
    assert len(body) == 52
    body += struct.pack("<I", zlib.crc32(body))
    if version == 2:
        body += hmac.new(TEST_KEY, body, hashlib.sha512).digest()[:32]  # HMAC-SHA-512-256
    return body


SEEDS = {
    # name: (mode byte, datagram)
    "v1_1axis": (0x01, datagram(1, 1, 7, 1_000_000_000, [1.5e-3], 1.0)),
    "v1_3axes": (0x01, datagram(1, 3, 0xFFFFFFFF, 123_456_789_012, [1e-3, -2e-3, 3e-3], 0.75)),
    "v2_1axis": (0x07, datagram(2, 1, 8, 1_000_010_000, [1.5e-3], 1.0)),
    "v2_3axes": (0x07, datagram(2, 3, 0, 987_654_321, [-4e-3, 5e-3, -6e-3], 0.5)),
    "v2_nan": (0x07, datagram(2, 1, 9, 1_000_020_000, [float("nan")], 1.0)),
}


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    write_seeds(output_dir(os.path.join(here, "corpus", "position_datagram")),
                {name: bytes([mode]) + dg for name, (mode, dg) in SEEDS.items()})
