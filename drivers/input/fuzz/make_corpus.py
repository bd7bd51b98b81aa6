#!/usr/bin/python3
"""Writes the evdev fuzzer's seed corpus (corpus/): a calibration of the three axes and a stream of
struct input_event records of a joystick session, in the harness's input layout (fuzz_input_layout.hpp,
docs/fuzzing.md). Written with Python's struct from linux/input-event-codes.h's values, not with the
project's code; drivers_input_unit_test (input_FuzzCorpus.*) checks that every seed decodes into frames.

  /usr/bin/python3 drivers/input/fuzz/make_corpus.py [DIR]     (default: drivers/input/fuzz/corpus)
"""
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "fuzz"))
from corpus_files import output_dir, write_seeds  # noqa: E402

EV_SYN, EV_KEY, EV_ABS = 0x00, 0x01, 0x03        # linux/input-event-codes.h
SYN_REPORT, SYN_DROPPED = 0, 3
ABS_X, ABS_Y, ABS_Z, ABS_RX = 0x00, 0x01, 0x02, 0x03
BTN_TRIGGER, BTN_THUMB = 0x120, 0x121             # the harness's deadman and reset buttons
UNUSED, INVERT = 0x80, 0x40                       # selector bits (fuzz_input_layout.hpp)


def axis(code, lo, hi, dead_zone_percent=5, invert=False):
    """Selector (code, dead zone in bits 8.., inversion in bit 6), min, max."""
    return struct.pack("<iii", code | (dead_zone_percent << 8) | (INVERT if invert else 0), lo, hi)


def unused():
    return struct.pack("<iii", UNUSED, -512, 511)


class Session:
    """input_event records on a 64-bit host: struct timeval (two longs), type, code, value."""

    def __init__(self):
        self.t_us = 1_000_000
        self.out = b""

    def event(self, type_, code, value):
        self.out += struct.pack("<qqHHi", self.t_us // 1_000_000, self.t_us % 1_000_000, type_, code, value)

    def frame(self, *changes):
        for type_, code, value in changes:
            self.event(type_, code, value)
        self.event(EV_SYN, SYN_REPORT, 0)
        self.t_us += 10_000  # 100 Hz, a typical stick


def press_and_move():
    s = Session()
    s.frame((EV_KEY, BTN_TRIGGER, 1))
    s.frame((EV_ABS, ABS_X, 300), (EV_ABS, ABS_Y, -200))
    s.frame((EV_ABS, ABS_Z, 511), (EV_KEY, BTN_TRIGGER, 2))  # autorepeat
    s.frame((EV_ABS, ABS_X, -512), (EV_ABS, ABS_Y, 0), (EV_ABS, ABS_Z, 0))
    s.frame((EV_KEY, BTN_TRIGGER, 0))
    return axis(ABS_X, -512, 511) + axis(ABS_Y, -512, 511) + axis(ABS_Z, -512, 511) + s.out


def dropped_while_held():
    s = Session()
    s.frame((EV_KEY, BTN_TRIGGER, 1), (EV_ABS, ABS_X, 100))
    s.event(EV_ABS, ABS_X, 400)
    s.event(EV_SYN, SYN_DROPPED, 0)  # the kernel's buffer overflowed: the frame up to SYN_REPORT is lost
    s.frame((EV_KEY, BTN_TRIGGER, 0))
    s.frame((EV_ABS, ABS_X, 200))
    s.frame((EV_KEY, BTN_TRIGGER, 1))  # a fresh press
    return axis(ABS_X, -512, 511, 10) + axis(ABS_Y, -512, 511, 10) + unused() + s.out


def reset_button():
    s = Session()
    s.frame((EV_KEY, BTN_THUMB, 1))
    s.frame((EV_KEY, BTN_THUMB, 0))
    return axis(ABS_X, -512, 511) + axis(ABS_Y, -512, 511) + unused() + s.out


def throttle_inverted():
    # A 0..1023 axis (center 511) on ABS_RX, inverted, no dead zone; one axis only.
    s = Session()
    s.frame((EV_KEY, BTN_TRIGGER, 1), (EV_ABS, ABS_RX, 1023))
    s.frame((EV_ABS, ABS_RX, 0))
    s.frame((EV_ABS, ABS_RX, 511))
    return axis(ABS_RX, 0, 1023, 0, invert=True) + unused() + unused() + s.out


SEEDS = {
    "press_and_move": press_and_move(),
    "dropped_while_held": dropped_while_held(),
    "reset_button": reset_button(),
    "throttle_inverted": throttle_inverted(),
}


if __name__ == "__main__":
    write_seeds(output_dir(os.path.join(HERE, "corpus")), SEEDS)
