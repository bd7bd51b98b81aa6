#!/usr/bin/python3
"""Plays an operator into a FIFO as Linux evdev records (struct input_event), for ema-controller's
[joystick] source = "evdev" with device = the FIFO (there is no uinput here; the driver's read path is the
same for a pipe and an evdev node, without the ioctls).

  joystick_player.py FIFO LOG [--wait-for FILE] STEP...

STEP is T=WHAT at T seconds after the start: WHAT is a comma-separated list of KEY:CODE:VALUE or
ABS:CODE:VALUE (one frame, closed by SYN_REPORT), "close" (the operator's device goes away: the FIFO is
closed and the controller reads end of stream), "open" (it is plugged in again: the FIFO is opened again;
frames written before the controller reopens it wait in the FIFO), "sigint:PIDFILE" (SIGINT to the process whose PID the
file holds: the operator stops the controller), or "sigstop:PIDFILE" and "sigcont:PIDFILE" (SIGSTOP and SIGCONT to
it: a process that the host stops scheduling and then resumes, hil.chaos). The FIFO is opened read-write, so opening never blocks
and the reader never sees end of stream before "close" (or the player's exit). Each step's CLOCK_REALTIME
instant is written to LOG as "<ns> <WHAT>" (for sigint: "<ns after> sigint <ns before>"), the first line
being "<ns> start" (the FIFO is held open). With --wait-for FILE, time 0 is when FILE appears (logged
as "<ns> go"): the script starts the controller, then creates FILE. Unless closed by a step, the FIFO
stays open for 1 s after the last step.
"""
import os
import signal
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


SIGNALS = {"sigstop": signal.SIGSTOP, "sigcont": signal.SIGCONT}


def pid_in(step):
    """The PID in the file a signal step names (sigint:FILE, sigstop:FILE, sigcont:FILE)."""
    with open(step.partition(":")[2]) as f:
        return int(f.read().split()[0])


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    fifo, log_path, args, steps = sys.argv[1], sys.argv[2], sys.argv[3:], []
    wait_for = None
    if args[:1] == ["--wait-for"]:
        wait_for, args = args[1], args[2:]
    for s in args:
        t, sep, what = s.partition("=")
        if not sep:
            sys.exit(f"joystick_player: step '{s}': expected T=WHAT")
        steps.append((float(t), what))
    fd = os.open(fifo, os.O_RDWR)
    with open(log_path, "w") as log:
        log.write(f"{time.clock_gettime_ns(time.CLOCK_REALTIME)} start\n")
        log.flush()
        if wait_for:
            deadline = time.monotonic() + 60.0
            while not os.path.exists(wait_for):
                if time.monotonic() > deadline:
                    sys.exit(f"joystick_player: {wait_for} did not appear within 60 s")
                time.sleep(0.005)
            log.write(f"{time.clock_gettime_ns(time.CLOCK_REALTIME)} go\n")
        t0 = time.monotonic()
        for t, what in steps:
            delay = t0 + t - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            if what == "close":
                os.close(fd)
                fd = -1
            elif what == "open":
                fd = os.open(fifo, os.O_RDWR)
            elif what.startswith("sigint:"):
                pid = pid_in(what)
                before = time.clock_gettime_ns(time.CLOCK_REALTIME)
                os.kill(pid, signal.SIGINT)
                what = f"sigint {before}"
            elif what.partition(":")[0] in SIGNALS:
                os.kill(pid_in(what), SIGNALS[what.partition(":")[0]])
            else:
                os.write(fd, frame(what))
            log.write(f"{time.clock_gettime_ns(time.CLOCK_REALTIME)} {what}\n")
            log.flush()
    if fd >= 0:
        # The device stays for a second after the last step, so a controller stopping on a sigint step
        # does not also see the operator's device vanish.
        time.sleep(1.0)
        os.close(fd)


if __name__ == "__main__":
    main()
