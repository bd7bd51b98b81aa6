#!/usr/bin/python3
"""Plays an operator into a FIFO as Linux evdev records (struct input_event), for ema-controller's
[joystick] source = "evdev" with device = the FIFO (there is no uinput here; the driver's read path is the
same for a pipe and an evdev node, without the ioctls).

  joystick_player.py FIFO LOG STEP...

STEP is T=WHAT at T seconds after the start: WHAT is a comma-separated list of KEY:CODE:VALUE or
ABS:CODE:VALUE (one frame, closed by SYN_REPORT), or "close" (the operator's device goes away: the FIFO
is closed and the controller reads end of stream). The FIFO is opened read-write, so opening never blocks
and the reader never sees end of stream before "close". Each step's CLOCK_REALTIME instant is written to
LOG as "<ns> <WHAT>", the first line being "<ns> start".
"""
import os
import struct
import sys
import time

EV_SYN, EV_KEY, EV_ABS = 0x00, 0x01, 0x03
SYN_REPORT = 0
TYPES = {"KEY": EV_KEY, "ABS": EV_ABS}
EVENT = struct.Struct("llHHi")  # struct input_event on a 64-bit Linux: timeval, type, code, value


def event(ev_type, code, value):
    ns = time.clock_gettime_ns(time.CLOCK_REALTIME)
    return EVENT.pack(ns // 1_000_000_000, (ns // 1000) % 1_000_000, ev_type, code, value)


def frame(what):
    out = b""
    for item in what.split(","):
        parts = item.split(":")
        if len(parts) != 3 or parts[0] not in TYPES:
            sys.exit(f"joystick_player: step item '{item}': expected KEY:CODE:VALUE or ABS:CODE:VALUE")
        out += event(TYPES[parts[0]], int(parts[1], 0), int(parts[2], 0))
    return out + event(EV_SYN, SYN_REPORT, 0)


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    fifo, log_path, steps = sys.argv[1], sys.argv[2], []
    for s in sys.argv[3:]:
        t, sep, what = s.partition("=")
        if not sep:
            sys.exit(f"joystick_player: step '{s}': expected T=WHAT")
        steps.append((float(t), what))
    fd = os.open(fifo, os.O_RDWR)
    t0 = time.monotonic()
    with open(log_path, "w") as log:
        log.write(f"{time.clock_gettime_ns(time.CLOCK_REALTIME)} start\n")
        for t, what in steps:
            delay = t0 + t - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            if what == "close":
                os.close(fd)
                fd = -1
            else:
                os.write(fd, frame(what))
            log.write(f"{time.clock_gettime_ns(time.CLOCK_REALTIME)} {what}\n")
            log.flush()
    if fd >= 0:
        os.close(fd)


if __name__ == "__main__":
    main()
